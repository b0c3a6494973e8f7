"""The PyTorch side of `legible bench diffusion`, timed in this process, so Rust (tch) and
PyTorch share one libtorch, its threads and the machine's load: one training step of the same
ConditionalUnet1D (diffusion_reference) with torch.optim.AdamW, and one guided chunk sampled the
paper's code's way (three passes of the network per denoising step)."""

import time

import torch
from torch.utils.flop_counter import FlopCounterMode

import diffusion_reference as ref


class TrainingStep:
    """One training step (forward, MSE to the noise, backward, AdamW) of the reference network
    on fixed random data; each call runs one and returns the seconds of its phases,
    [forward and MSE, zero_grad and backward, AdamW step]. The Rust side calls it in turn with
    its own step, so both see the machine in the same state.

    config: input_dim, global_cond_dim, diffusion_step_embed_dim, down_dims, kernel_size,
    n_groups (UnetConfig's fields). bf16: the forward under torch.autocast("cpu", bfloat16),
    mixed precision as PyTorch does it on a CPU (weights, loss and AdamW in fp32)."""

    def __init__(self, config: dict, batch: int, horizon: int, bf16: bool = False):
        torch.manual_seed(0)
        self.bf16 = bf16
        self.network = _network(config)
        self.optimizer = torch.optim.AdamW(self.network.parameters(), lr=1e-4,
                                           betas=(0.95, 0.999), weight_decay=1e-6)
        self.sample = torch.randn(batch, horizon, config["input_dim"])
        self.noise = torch.randn_like(self.sample)
        self.steps = torch.randint(0, 100, (batch,))
        self.condition = torch.randn(batch, config["global_cond_dim"])

    def __call__(self) -> list:
        started = time.perf_counter()
        with torch.autocast("cpu", dtype=torch.bfloat16, enabled=self.bf16):
            predicted = self.network(self.sample, self.steps, self.condition)
        loss = torch.nn.functional.mse_loss(predicted.float(), self.noise)
        forward = time.perf_counter()
        self.optimizer.zero_grad()
        loss.backward()
        backward = time.perf_counter()
        self.optimizer.step()
        return [forward - started, backward - forward, time.perf_counter() - backward]


class GuidedChunk:
    """One guided chunk of `environments` rows the paper's code's way: at each of the schedule's
    DDPM steps, three passes of the reference network (g*, g⁻, ∅), combined by Eq. 6,
    ε̄ = (1 + w) ε(g*) − α w ε(g⁻) − (1 − α) w ε(∅), then the reverse step. Each call samples one
    chunk (no_grad) into `self.chunk` and returns its seconds.

    The global condition is [τ_s observations, the goal repeated τ_s times], the null token
    zeros, as the crate builds it; config["global_cond_dim"] must be 2 τ_s D_o."""

    def __init__(self, config: dict, environments: int, horizon: int, observation_steps: int,
                 observation_dim: int, diffusion_steps: int, weight: float, alpha: float):
        torch.manual_seed(0)
        self.network = _network(config).eval()
        width = observation_steps * observation_dim
        observations = torch.randn(environments, width)
        goals = [torch.randn(environments, observation_dim).repeat(1, observation_steps),
                 torch.randn(environments, observation_dim).repeat(1, observation_steps),
                 torch.zeros(environments, width)]
        self.conditions = [torch.cat([observations, goal], 1) for goal in goals]
        self.coefficients = [1 + weight, -alpha * weight, -(1 - alpha) * weight]
        self.betas = ref.squaredcos_cap_v2_betas(diffusion_steps)
        self.shape = (environments, horizon, config["input_dim"])

    def __call__(self) -> float:
        generator = torch.Generator().manual_seed(1)
        started = time.perf_counter()
        with torch.no_grad():
            x = torch.randn(self.shape, generator=generator)
            for k in reversed(range(len(self.betas))):
                steps = torch.full((self.shape[0],), k)
                epsilon = sum(coefficient * self.network(x, steps, condition)
                              for condition, coefficient in zip(self.conditions,
                                                                self.coefficients))
                x = ref.ddpm_step(x, epsilon, k, self.betas,
                                  torch.randn(self.shape, generator=generator))
        seconds = time.perf_counter() - started
        self.chunk = x
        return seconds


def flops(config: dict, batch: int, horizon: int) -> list:
    """[forward, training step] floating-point operations of the reference network as
    PyTorch's FlopCounterMode counts them (convolutions and matrix products, two a
    multiply-add): one forward, then one forward, MSE and backward. The independent count the
    crate's UnetConfig::forward_flops is checked against."""
    torch.manual_seed(0)
    network = _network(config)
    sample = torch.randn(batch, horizon, config["input_dim"])
    steps = torch.randint(0, 100, (batch,))
    condition = torch.randn(batch, config["global_cond_dim"])
    with torch.no_grad(), FlopCounterMode(display=False) as counter:
        network(sample, steps, condition)
    forward = counter.get_total_flops()
    with FlopCounterMode(display=False) as counter:
        torch.nn.functional.mse_loss(network(sample, steps, condition), sample).backward()
    return [forward, counter.get_total_flops()]


def _network(config: dict) -> ref.ConditionalUnet1D:
    return ref.ConditionalUnet1D(
        config["input_dim"], config["global_cond_dim"], config["diffusion_step_embed_dim"],
        config["down_dims"], config["kernel_size"], config["n_groups"])
