"""The PyTorch reference for `src/diffusion/`: Diffusion Policy's ConditionalUnet1D and the DDPM
and DDIM formulas, written from the architecture (Chi et al. 2023, `conditional_unet1d.py`,
`conv1d_components.py`, `positional_embedding.py`; diffusers' DDPMScheduler/DDIMScheduler of
the 0.11 line that Diffusion Policy pins). Used only as the tests' reference and by the
training benchmark; the project trains and samples in Rust through tch.

Parameter names are those of diffusion_policy's `state_dict` (`down_modules.0.0.blocks.0.block.0
.weight`, ...), so weights move between the two by name. Shapes: sample (B, T, D_a), timestep
(B,), global_cond (B, C); the network works channels-first inside.

Also here: a dependency-free reader and writer of the safetensors format (the `safetensors`
package is not in the environment), through numpy.
"""

import json
import math
import struct

import numpy as np
import torch
from torch import nn

# ---------------------------------------------------------------------------------------------
# Network


class SinusoidalPosEmb(nn.Module):
    """(B,) diffusion steps -> (B, dim): [sin(k·f_i), cos(k·f_i)], f_i = 10000^(-i/(dim/2 - 1)),
    in torch's default floating dtype, as upstream."""

    def __init__(self, dim: int):
        super().__init__()
        self.dim = dim

    def forward(self, steps):
        half = self.dim // 2
        frequencies = torch.exp(
            torch.arange(half, device=steps.device) * -(math.log(10000.0) / (half - 1)))
        arguments = steps[:, None] * frequencies[None, :]
        return torch.cat((arguments.sin(), arguments.cos()), dim=-1)


class Conv1dBlock(nn.Module):
    """Conv1d (same padding) -> GroupNorm -> Mish, on (B, C, T)."""

    def __init__(self, in_channels: int, out_channels: int, kernel_size: int, n_groups: int = 8):
        super().__init__()
        self.block = nn.Sequential(
            nn.Conv1d(in_channels, out_channels, kernel_size, padding=kernel_size // 2),
            nn.GroupNorm(n_groups, out_channels),
            nn.Mish(),
        )

    def forward(self, x):
        return self.block(x)


class Downsample1d(nn.Module):
    def __init__(self, dim: int):
        super().__init__()
        self.conv = nn.Conv1d(dim, dim, 3, 2, 1)

    def forward(self, x):
        return self.conv(x)


class Upsample1d(nn.Module):
    def __init__(self, dim: int):
        super().__init__()
        self.conv = nn.ConvTranspose1d(dim, dim, 4, 2, 1)

    def forward(self, x):
        return self.conv(x)


class Unsqueeze(nn.Module):
    """(B, C) -> (B, C, 1); no parameters (diffusion_policy's einops Rearrange)."""

    def forward(self, x):
        return x[:, :, None]


class ConditionalResidualBlock1D(nn.Module):
    """Two Conv1dBlocks with FiLM between them: out = scale(c) · block0(x) + bias(c), then
    block1, plus a residual (1×1 conv when the channel count changes)."""

    def __init__(self, in_channels, out_channels, cond_dim, kernel_size=3, n_groups=8):
        super().__init__()
        self.blocks = nn.ModuleList([
            Conv1dBlock(in_channels, out_channels, kernel_size, n_groups=n_groups),
            Conv1dBlock(out_channels, out_channels, kernel_size, n_groups=n_groups),
        ])
        self.out_channels = out_channels
        self.cond_encoder = nn.Sequential(nn.Mish(), nn.Linear(cond_dim, 2 * out_channels),
                                          Unsqueeze())
        self.residual_conv = (nn.Conv1d(in_channels, out_channels, 1)
                              if in_channels != out_channels else nn.Identity())

    def forward(self, x, cond):
        out = self.blocks[0](x)
        embed = self.cond_encoder(cond).reshape(cond.shape[0], 2, self.out_channels, 1)
        out = embed[:, 0] * out + embed[:, 1]
        out = self.blocks[1](out)
        return out + self.residual_conv(x)


class ConditionalUnet1D(nn.Module):
    """Diffusion Policy's 1-D U-Net with a global condition and FiLM (cond_predict_scale=True)."""

    def __init__(self, input_dim, global_cond_dim, diffusion_step_embed_dim=256,
                 down_dims=(256, 512, 1024), kernel_size=3, n_groups=8):
        super().__init__()
        all_dims = [input_dim] + list(down_dims)
        start_dim = down_dims[0]
        dsed = diffusion_step_embed_dim
        self.diffusion_step_encoder = nn.Sequential(
            SinusoidalPosEmb(dsed), nn.Linear(dsed, 4 * dsed), nn.Mish(), nn.Linear(4 * dsed, dsed))
        cond_dim = dsed + global_cond_dim
        in_out = list(zip(all_dims[:-1], all_dims[1:]))

        def block(a, b):
            return ConditionalResidualBlock1D(a, b, cond_dim, kernel_size, n_groups)

        mid_dim = all_dims[-1]
        self.mid_modules = nn.ModuleList([block(mid_dim, mid_dim), block(mid_dim, mid_dim)])
        self.down_modules = nn.ModuleList()
        for index, (dim_in, dim_out) in enumerate(in_out):
            last = index == len(in_out) - 1
            self.down_modules.append(nn.ModuleList([
                block(dim_in, dim_out), block(dim_out, dim_out),
                nn.Identity() if last else Downsample1d(dim_out)]))
        # As in diffusion_policy, every up level upsamples (its `is_last` is never true there).
        self.up_modules = nn.ModuleList()
        for dim_in, dim_out in reversed(in_out[1:]):
            self.up_modules.append(nn.ModuleList([
                block(2 * dim_out, dim_in), block(dim_in, dim_in), Upsample1d(dim_in)]))
        # As in diffusion_policy, the final block keeps GroupNorm's default of 8 groups.
        self.final_conv = nn.Sequential(Conv1dBlock(start_dim, start_dim, kernel_size),
                                        nn.Conv1d(start_dim, input_dim, 1))

    def forward(self, sample, timestep, global_cond):
        """sample (B, T, D), timestep (B,) integers, global_cond (B, C) -> (B, T, D)."""
        x = sample.transpose(1, 2)
        feature = torch.cat([self.diffusion_step_encoder(timestep), global_cond], dim=-1)
        skips = []
        for resnet, resnet2, downsample in self.down_modules:
            x = resnet2(resnet(x, feature), feature)
            skips.append(x)
            x = downsample(x)
        for module in self.mid_modules:
            x = module(x, feature)
        for resnet, resnet2, upsample in self.up_modules:
            x = torch.cat((x, skips.pop()), dim=1)
            x = upsample(resnet2(resnet(x, feature), feature))
        return self.final_conv(x).transpose(1, 2)


# ---------------------------------------------------------------------------------------------
# Noise schedule (diffusers' names), float64


def squaredcos_cap_v2_betas(steps: int, max_beta: float = 0.999) -> np.ndarray:
    """β_k = min(1 − ᾱ((k+1)/N)/ᾱ(k/N), max_beta), ᾱ(s) = cos²((s + 0.008)/1.008 · π/2)."""
    def alpha_bar(s):
        return math.cos((s + 0.008) / 1.008 * math.pi / 2) ** 2
    return np.array([min(1 - alpha_bar((k + 1) / steps) / alpha_bar(k / steps), max_beta)
                     for k in range(steps)])


def ddpm_step(x_t, epsilon, k, betas, noise, clip=True):
    """One reverse DDPM step x_k -> x_{k-1} (ε-prediction, fixed_small variance, clipped x̂_0)."""
    alphas_cumprod = np.cumprod(1 - betas)
    a_t = alphas_cumprod[k]
    a_prev = alphas_cumprod[k - 1] if k > 0 else 1.0
    x0 = (x_t - math.sqrt(1 - a_t) * epsilon) / math.sqrt(a_t)
    if clip:
        x0 = x0.clamp(-1, 1)
    mean = (math.sqrt(a_prev) * betas[k] / (1 - a_t)) * x0 \
        + (math.sqrt(1 - betas[k]) * (1 - a_prev) / (1 - a_t)) * x_t
    if k == 0:
        return mean
    variance = max((1 - a_prev) / (1 - a_t) * betas[k], 1e-20)
    return mean + math.sqrt(variance) * noise


# ---------------------------------------------------------------------------------------------
# safetensors, without the package

_DTYPES = {"F64": np.float64, "F32": np.float32, "I64": np.int64, "U8": np.uint8}
_NAMES = {np.dtype(v): k for k, v in _DTYPES.items()}


def save_safetensors(path: str, tensors: dict) -> None:
    """Writes name -> array (or torch tensor) as a safetensors file, names sorted."""
    header, blobs, offset = {}, [], 0
    for name in sorted(tensors):
        value = tensors[name]
        if isinstance(value, torch.Tensor):
            value = value.detach().cpu().numpy()
        array = np.ascontiguousarray(value)
        blob = array.astype(array.dtype.newbyteorder("<"), copy=False).tobytes()
        header[name] = {"dtype": _NAMES[array.dtype], "shape": list(array.shape),
                        "data_offsets": [offset, offset + len(blob)]}
        blobs.append(blob)
        offset += len(blob)
    text = json.dumps(header, separators=(",", ":")).encode()
    text += b" " * (-len(text) % 8)
    with open(path, "wb") as file:
        file.write(struct.pack("<Q", len(text)))
        file.write(text)
        for blob in blobs:
            file.write(blob)


def load_safetensors(path: str) -> dict:
    """Reads a safetensors file into name -> numpy array."""
    with open(path, "rb") as file:
        data = file.read()
    (length,) = struct.unpack("<Q", data[:8])
    header = json.loads(data[8:8 + length])
    header.pop("__metadata__", None)
    body = data[8 + length:]
    arrays = {}
    for name, entry in header.items():
        start, end = entry["data_offsets"]
        arrays[name] = np.frombuffer(body[start:end], dtype=_DTYPES[entry["dtype"]]).reshape(
            entry["shape"]).copy()
    return arrays
