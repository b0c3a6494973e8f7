"""PyTorch references of the two baselines legible trains in Rust (src/baselines/), written from
the peers' code (real-stanford/diffusion_policy `ibc_dfo_lowdim_policy.py`, the authors'
goal-conditioned variant on MBronars/diffusion_policy_robo branch RAL, and jeffacce/play-to-policy's
minGPT and BeT head) so that the Rust tests (tests/baselines.rs) can compare forward passes,
losses and gradients parameter by parameter. Parameter names are the peers' `state_dict` names.

- `IbcEnergy`: an MLP over [observations | goal repeated per step | action] to one logit (the
  negative energy), ReLU and dropout between four hidden layers (`dense0` .. `dense4`).
  `info_nce` is upstream's `compute_loss` with the negatives passed in: cross-entropy of the
  positive, at index 0, against them.
- `BetGpt`: minGPT (pre-LayerNorm blocks of causal self-attention and a 4x GELU MLP) over the
  goal tokens prepended to the observation tokens, and a head of k bin logits and k offsets of
  D_a each at every observation position. `bet_loss` is the focal loss (gamma) on the bins plus
  `offset_scale` times the MSE of the true bin's offset.
"""

import math

import torch
from torch import nn
from torch.nn import functional as F


class IbcEnergy(nn.Module):
    def __init__(self, in_channels: int, width: int, dropout: float = 0.0):
        super().__init__()
        self.dense0 = nn.Linear(in_channels, width)
        self.dense1 = nn.Linear(width, width)
        self.dense2 = nn.Linear(width, width)
        self.dense3 = nn.Linear(width, width)
        self.dense4 = nn.Linear(width, 1)
        self.dropout = dropout

    def forward(self, obs, goal, action):
        """obs (B, To, Do), goal (B, Do), action (B, N, Ta, Da) -> logits (B, N)."""
        batch, count = action.shape[:2]
        steps = obs.shape[1]
        condition = torch.cat([obs.reshape(batch, -1), goal.repeat(1, steps)], dim=-1)
        condition = condition.reshape(batch, 1, -1).expand(-1, count, -1)
        x = torch.cat([condition, action.reshape(batch, count, -1)], dim=-1)
        x = x.reshape(batch * count, -1)
        for dense in (self.dense0, self.dense1, self.dense2, self.dense3):
            x = F.dropout(torch.relu(dense(x)), self.dropout, self.training)
        return self.dense4(x).reshape(batch, count)


def info_nce(model, obs, goal, positive, negatives):
    """positive (B, Ta, Da), negatives (B, N, Ta, Da): upstream's cross-entropy, label 0."""
    samples = torch.cat([positive.unsqueeze(1), negatives], dim=1)
    logits = model(obs, goal, samples)
    labels = torch.zeros(logits.shape[0], dtype=torch.int64)
    return F.cross_entropy(logits, labels)


class CausalSelfAttention(nn.Module):
    def __init__(self, width: int, heads: int, block: int):
        super().__init__()
        self.key = nn.Linear(width, width)
        self.query = nn.Linear(width, width)
        self.value = nn.Linear(width, width)
        self.proj = nn.Linear(width, width)
        self.heads = heads
        self.register_buffer("mask", torch.tril(torch.ones(block, block)).view(1, 1, block, block))

    def forward(self, x):
        batch, length, width = x.shape
        split = lambda t: t.view(batch, length, self.heads, width // self.heads).transpose(1, 2)
        k, q, v = split(self.key(x)), split(self.query(x)), split(self.value(x))
        att = (q @ k.transpose(-2, -1)) * (1.0 / math.sqrt(k.size(-1)))
        att = att.masked_fill(self.mask[:, :, :length, :length] == 0, float("-inf"))
        att = F.softmax(att, dim=-1)
        y = (att @ v).transpose(1, 2).contiguous().view(batch, length, width)
        return self.proj(y)


class Block(nn.Module):
    def __init__(self, width: int, heads: int, block: int):
        super().__init__()
        self.ln1 = nn.LayerNorm(width)
        self.ln2 = nn.LayerNorm(width)
        self.attn = CausalSelfAttention(width, heads, block)
        self.mlp = nn.Sequential(nn.Linear(width, 4 * width), nn.GELU(),
                                 nn.Linear(4 * width, width))

    def forward(self, x):
        x = x + self.attn(self.ln1(x))
        return x + self.mlp(self.ln2(x))


class BetGpt(nn.Module):
    def __init__(self, input_dim: int, action_dim: int, bins: int, width: int, heads: int,
                 layers: int, window: int):
        super().__init__()
        block = 2 * window
        self.tok_emb = nn.Linear(input_dim, width)
        self.pos_emb = nn.Parameter(torch.zeros(1, block, width))
        self.blocks = nn.Sequential(*[Block(width, heads, block) for _ in range(layers)])
        self.ln_f = nn.LayerNorm(width)
        self.head = nn.Linear(width, bins * (1 + action_dim), bias=False)
        self.bins, self.action_dim = bins, action_dim

    def forward(self, obs, goal):
        """obs (B, W, Do), goal (B, Do) -> logits (B, W, k), offsets (B, W, k, Da)."""
        window = obs.shape[1]
        tokens = torch.cat([goal.unsqueeze(1).expand(-1, window, -1), obs], dim=1)
        x = self.tok_emb(tokens) + self.pos_emb[:, :tokens.shape[1]]
        x = self.ln_f(self.blocks(x))
        out = self.head(x)[:, window:]
        logits = out[..., :self.bins]
        offsets = out[..., self.bins:].reshape(*out.shape[:2], self.bins, self.action_dim)
        return logits, offsets


def focal_loss(logits, target, gamma):
    """BeT's FocalLoss: mean of -(1 - p_t)^gamma log p_t."""
    logp = F.log_softmax(logits, dim=-1).gather(1, target.view(-1, 1)).view(-1)
    return (-((1 - logp.exp()) ** gamma) * logp).mean()


def bet_loss(model, obs, goal, actions, centers, gamma, offset_scale):
    """actions (B, W, Da) normalized; centers (k, Da). The true bin is the nearest center."""
    logits, offsets = model(obs, goal)
    flat = actions.reshape(-1, actions.shape[-1])
    bins = torch.cdist(flat, centers).argmin(dim=1)
    target_offsets = flat - centers[bins]
    offsets = offsets.reshape(-1, centers.shape[0], centers.shape[1])
    chosen = offsets[torch.arange(offsets.shape[0]), bins]
    class_loss = focal_loss(logits.reshape(-1, centers.shape[0]), bins, gamma)
    return class_loss + offset_scale * F.mse_loss(chosen, target_offsets), bins
