"""The PyTorch side of `legible bench diffusion`: one training step of the same ConditionalUnet1D
(diffusion_reference) with torch.optim.AdamW, timed in this process, so Rust (tch) and PyTorch
share one libtorch, its threads and the machine's load."""

import time

import torch

import diffusion_reference as ref


def training_step_seconds(config: dict, batch: int, horizon: int, repeats: int,
                          warmup: int = 2) -> list:
    """Seconds of each of `repeats` training steps (forward, MSE to the noise, backward, AdamW)
    at `batch` chunks of `horizon` × input_dim, after `warmup` untimed steps.

    config: input_dim, global_cond_dim, diffusion_step_embed_dim, down_dims, kernel_size,
    n_groups (UnetConfig's fields)."""
    torch.manual_seed(0)
    network = ref.ConditionalUnet1D(
        config["input_dim"], config["global_cond_dim"], config["diffusion_step_embed_dim"],
        config["down_dims"], config["kernel_size"], config["n_groups"])
    optimizer = torch.optim.AdamW(network.parameters(), lr=1e-4, betas=(0.95, 0.999),
                                  weight_decay=1e-6)
    sample = torch.randn(batch, horizon, config["input_dim"])
    noise = torch.randn_like(sample)
    steps = torch.randint(0, 100, (batch,))
    condition = torch.randn(batch, config["global_cond_dim"])
    seconds = []
    for index in range(warmup + repeats):
        started = time.perf_counter()
        loss = torch.nn.functional.mse_loss(network(sample, steps, condition), noise)
        optimizer.zero_grad()
        loss.backward()
        optimizer.step()
        if index >= warmup:
            seconds.append(time.perf_counter() - started)
    return seconds


def parameter_count(config: dict) -> int:
    network = ref.ConditionalUnet1D(
        config["input_dim"], config["global_cond_dim"], config["diffusion_step_embed_dim"],
        config["down_dims"], config["kernel_size"], config["n_groups"])
    return sum(p.numel() for p in network.parameters())
