"""Tests of diffusion_reference, and the golden files the Rust tests (tests/diffusion.rs) compare
against:

- tests/data/unet_golden.safetensors: a tiny ConditionalUnet1D in float64 with seeded, perturbed
  weights (`param.<state_dict name>`), inputs, its output and the gradient of a scalar loss
  with respect to every parameter (`grad.<name>`) and to the input sample;
- tests/data/scheduler_golden.safetensors: the squaredcos_cap_v2 schedule, the fixed_small
  posterior variance, DDPM and DDIM reverse steps, from the formulas written out here
  (independently of diffusion_reference and of the Rust code).

Each file is written when missing or when LEGIBLE_REGENERATE_GOLDEN=1; otherwise the test checks
that the committed file is what this code produces on this machine, to the precision the
arithmetic has (golden.py: terms × ε × each family's scale).
"""

import json
import math

import numpy as np
import pytest
import torch

import diffusion_reference as ref
from golden import DATA, check_or_write, family_errors, float64_bound, network_terms

# Values drawn by a seeded generator (Box–Muller's or the ziggurat's log and cosine): a few ulps.
DRAWN_TERMS = 4

# The tiny network of the golden file: three levels, n_groups 4 (the final block keeps 8).
GOLDEN_CONFIG = {"input_dim": 4, "global_cond_dim": 6, "diffusion_step_embed_dim": 8,
                 "down_dims": [8, 8, 16], "kernel_size": 3, "n_groups": 4,
                 "batch": 3, "horizon": 16}


def small_network(**overrides):
    arguments = dict(input_dim=4, global_cond_dim=40, diffusion_step_embed_dim=64,
                     down_dims=(64, 128, 256), kernel_size=5, n_groups=8)
    arguments.update(overrides)
    return ref.ConditionalUnet1D(**arguments)


def test_parameter_names_are_diffusion_policys_state_dict_names():
    names = set(small_network().state_dict())
    for name in ["diffusion_step_encoder.1.weight", "diffusion_step_encoder.3.bias",
                 "down_modules.0.0.blocks.0.block.0.weight",
                 "down_modules.0.0.blocks.0.block.1.weight",
                 "down_modules.0.0.blocks.1.block.1.bias",
                 "down_modules.0.0.cond_encoder.1.weight",
                 "down_modules.0.0.residual_conv.weight", "down_modules.1.2.conv.weight",
                 "mid_modules.1.cond_encoder.1.bias", "up_modules.0.0.residual_conv.weight",
                 "up_modules.1.2.conv.weight", "final_conv.0.block.0.weight",
                 "final_conv.0.block.1.weight", "final_conv.1.weight"]:
        assert name in names, name
    # The deepest down level has no Downsample; blocks of equal widths no residual conv.
    assert not any(n.startswith("down_modules.2.2.") for n in names)
    assert "down_modules.0.1.residual_conv.weight" not in names
    # FiLM: the condition predicts a scale and a bias per channel.
    shapes = {k: tuple(v.shape) for k, v in small_network().state_dict().items()}
    assert shapes["down_modules.0.0.cond_encoder.1.weight"] == (128, 64 + 40)
    assert shapes["up_modules.0.0.blocks.0.block.0.weight"] == (128, 512, 5)
    assert shapes["up_modules.0.2.conv.weight"] == (128, 128, 4)


def test_the_network_maps_chunks_to_chunks_of_the_same_shape():
    torch.manual_seed(0)
    network = small_network()
    sample = torch.randn(5, 16, 4)
    out = network(sample, torch.tensor([0, 1, 50, 98, 99]), torch.randn(5, 40))
    assert out.shape == (5, 16, 4)
    assert torch.isfinite(out).all()


@pytest.fixture
def float64():
    """torch's default dtype float64 for one test (the step embedding follows it, as upstream)."""
    previous = torch.get_default_dtype()
    torch.set_default_dtype(torch.float64)
    yield
    torch.set_default_dtype(previous)


def test_sinusoidal_embedding_matches_its_formula(float64):
    steps = torch.tensor([0, 3, 77])
    embedding = ref.SinusoidalPosEmb(8)(steps)
    frequencies = [10000 ** (-i / 3) for i in range(4)]
    expected = [[math.sin(k * f) for f in frequencies] + [math.cos(k * f) for f in frequencies]
                for k in steps.tolist()]
    np.testing.assert_allclose(embedding.numpy(), expected, rtol=1e-12, atol=1e-12)


def test_safetensors_round_trip(tmp_path):
    arrays = {"b": np.arange(6, dtype=np.float64).reshape(2, 3), "a": np.array([1, 2], np.int64),
              "c": np.frombuffer(b"{}", np.uint8), "d": np.ones((1, 2, 2), np.float32)}
    ref.save_safetensors(str(tmp_path / "x.safetensors"), arrays)
    back = ref.load_safetensors(str(tmp_path / "x.safetensors"))
    for name, array in arrays.items():
        assert back[name].dtype == array.dtype
        np.testing.assert_array_equal(back[name], array)


def golden_network_tensors(moved: str = "") -> dict:
    """Call with torch's default dtype float64. `moved` names a parameter whose first weight is
    moved by a millionth of itself after the draw."""
    config = GOLDEN_CONFIG
    torch.manual_seed(0)
    network = ref.ConditionalUnet1D(
        config["input_dim"], config["global_cond_dim"], config["diffusion_step_embed_dim"],
        config["down_dims"], config["kernel_size"], config["n_groups"]).double()
    # Perturb every parameter, GroupNorm's ones and zeros included, so each one matters.
    with torch.no_grad():
        for parameter in network.parameters():
            parameter.add_(0.1 * torch.randn_like(parameter))
        if moved:
            network.get_parameter(moved).view(-1)[0] *= 1 + 1e-6
    batch, horizon = config["batch"], config["horizon"]
    sample = torch.randn(batch, horizon, config["input_dim"], dtype=torch.float64,
                         requires_grad=True)
    timestep = torch.tensor([0, 17, 99], dtype=torch.int64)
    global_cond = torch.randn(batch, config["global_cond_dim"], dtype=torch.float64)
    loss_weights = torch.randn(batch, horizon, config["input_dim"], dtype=torch.float64)
    output = network(sample, timestep, global_cond)
    (output * loss_weights).sum().backward()

    tensors = {"config.json": np.frombuffer(json.dumps(config).encode(), np.uint8),
               "input.sample": sample.detach(), "input.timestep": timestep,
               "input.global_cond": global_cond, "input.loss_weights": loss_weights,
               "output": output.detach(), "grad_input.sample": sample.grad}
    for name, parameter in network.named_parameters():
        tensors[f"param.{name}"] = parameter.detach()
        tensors[f"grad.{name}"] = parameter.grad
    return tensors


def unet_families(tensors: dict) -> list:
    weights = [v for n, v in tensors.items() if n.startswith("param.")]
    terms = network_terms(weights, GOLDEN_CONFIG["batch"] * GOLDEN_CONFIG["horizon"])
    return [
        # Drawn by torch's seeded generator: Box–Muller's log, sqrt and cosine, a few ulps.
        ("drawn", ["param.", "input."], DRAWN_TERMS),
        ("output", ["output"], terms),
        # Every gradient against the network's largest (final_conv.0.block.0.bias's is zero
        # analytically: one channel a GroupNorm group cancels it).
        ("gradients", ["grad.", "grad_input."], terms),
    ]


def test_unet_golden_file(float64):
    tensors = golden_network_tensors()
    assert len([n for n in tensors if n.startswith("grad.")]) == \
        len([n for n in tensors if n.startswith("param.")])
    check_or_write(DATA / "unet_golden.safetensors", tensors, unet_families(tensors))


def test_a_weight_moved_by_a_millionth_fails_the_golden_bound(float64):
    # The weight whose gradient differed most between two CPUs (issue #28), moved by 1e-6 of
    # itself: the output or the gradients leave their bound (the weights themselves are put
    # back, so that only what the network computes from them is compared).
    stored = ref.load_safetensors(str(DATA / "unet_golden.safetensors"))
    tensors = golden_network_tensors(moved="down_modules.1.0.blocks.1.block.0.weight")
    tensors.update({n: stored[n] for n in tensors if n.startswith("param.")})
    errors = family_errors(stored, tensors, unet_families(tensors))
    assert any(e["difference"] > e["bound"] for e in errors[1:]), errors


# --- The schedule, written out from Ho et al. (2020) and Nichol & Dhariwal (2021) ---------------

K = 100
# Terms of every computed value of the scheduler's file: the K factors of ᾱ, each carrying a β's
# error of about 16 ulps (two squared cosines, a ratio, a difference near 1), and a reverse
# step's few dozen operations (x̂₀'s 1/√ᾱ_k, at most √(1/0.001) ≈ 32 after the posterior
# coefficient). tests/diffusion.rs bounds its own schedule by the same count.
SCHEDULE_TERMS = 17 * K + 64


def independent_schedule():
    def alpha_bar(s):
        return np.cos((s + 0.008) / 1.008 * np.pi / 2) ** 2
    k = np.arange(K)
    betas = np.minimum(1 - alpha_bar((k + 1) / K) / alpha_bar(k / K), 0.999)
    alphas_cumprod = np.cumprod(1 - betas)
    before = np.concatenate([[1.0], alphas_cumprod[:-1]])
    posterior_variance = np.maximum((1 - before) / (1 - alphas_cumprod) * betas, 1e-20)
    return betas, alphas_cumprod, before, posterior_variance


def independent_ddpm_step(x, eps, k, noise):
    betas, ac, before, variance = independent_schedule()
    x0 = np.clip((x - np.sqrt(1 - ac[k]) * eps) / np.sqrt(ac[k]), -1, 1)
    # Posterior mean μ̃(x_k, x̂_0) (Ho et al., Eq. 7).
    mean = (np.sqrt(before[k]) * betas[k] / (1 - ac[k])) * x0 \
        + (np.sqrt(1 - betas[k]) * (1 - before[k]) / (1 - ac[k])) * x
    return mean + (np.sqrt(variance[k]) * noise if k > 0 else 0)


def independent_ddim_step(x, eps, k, previous, eta=0.0, clip="raw-epsilon", noise=None):
    # Song et al. (2021), Eq. 12, as diffusers' DDIMScheduler.step writes it: σ from η and
    # `_get_variance`, x̂_0 clipped unless `clip` is "off", and with "rederived-epsilon" the
    # direction's ε re-derived from the clipped x̂_0 (`use_clipped_model_output=True`).
    _, ac, _, _ = independent_schedule()
    a_t = ac[k]
    a_prev = ac[previous] if previous is not None else 1.0
    x0 = (x - np.sqrt(1 - a_t) * eps) / np.sqrt(a_t)
    if clip != "off":
        x0 = np.clip(x0, -1, 1)
    if clip == "rederived-epsilon":
        eps = (x - np.sqrt(a_t) * x0) / np.sqrt(1 - a_t)
    variance = (1 - a_prev) / (1 - a_t) * (1 - a_t / a_prev)
    sigma = eta * np.sqrt(variance)
    stepped = np.sqrt(a_prev) * x0 + np.sqrt(1 - a_prev - sigma ** 2) * eps
    return stepped + (sigma * noise if eta > 0 else 0)


def scheduler_golden_tensors() -> dict:
    betas, alphas_cumprod, _, posterior_variance = independent_schedule()
    rng = np.random.default_rng(0)
    # Large enough that some x̂_0 are clipped.
    x = 1.5 * rng.standard_normal((2, 16, 4))
    eps = rng.standard_normal((2, 16, 4))
    noise = rng.standard_normal((2, 16, 4))
    tensors = {"betas": betas, "alphas_cumprod": alphas_cumprod,
               "posterior_variance": posterior_variance, "x": x, "epsilon": eps, "noise": noise}
    for k in (99, 50, 1, 0):
        tensors[f"ddpm.{k}"] = independent_ddpm_step(x, eps, k, noise)
    # DDIM with 10 steps visits 90, 80, ..., 0.
    tensors["ddim10.90"] = independent_ddim_step(x, eps, 90, 80)
    tensors["ddim10.0"] = independent_ddim_step(x, eps, 0, None)
    # The variants of the kitchen's sampler experiment (issue #31): each clipping, and η.
    for clip in ("rederived-epsilon", "off"):
        tensors[f"ddim10.90.{clip}"] = independent_ddim_step(x, eps, 90, 80, clip=clip)
    tensors["ddim10.90.eta0.5"] = independent_ddim_step(x, eps, 90, 80, eta=0.5, noise=noise)
    tensors["ddim10.90.eta1.rederived-epsilon"] = independent_ddim_step(
        x, eps, 90, 80, eta=1.0, clip="rederived-epsilon", noise=noise)
    # Past step 0 σ is 0 whatever η.
    tensors["ddim10.0.eta1"] = independent_ddim_step(x, eps, 0, None, eta=1.0, noise=noise)
    return tensors


def test_the_reference_schedule_agrees_with_the_independent_formulas():
    betas, alphas_cumprod, _, _ = independent_schedule()
    # β = 1 − a ratio near 1: an absolute error at scale 1, not relative to a small β.
    np.testing.assert_allclose(ref.squaredcos_cap_v2_betas(K), betas, rtol=0,
                               atol=float64_bound(SCHEDULE_TERMS, 1.0))
    # Without the cap, ᾱ_k telescopes to ᾱ((k+1)/K)/ᾱ(0).
    s = np.arange(1, K + 1) / K
    telescoped = np.cos((s + 0.008) / 1.008 * np.pi / 2) ** 2 / np.cos(0.008 / 1.008 * np.pi / 2) ** 2
    # A product of k ratios against one ratio: about 4k ulps relative (k < 100), per element.
    np.testing.assert_allclose(alphas_cumprod[:-1], telescoped[:-1], rtol=1e-12)
    assert betas[-1] == 0.999
    tensors = scheduler_golden_tensors()
    x, eps, noise = (torch.from_numpy(tensors[n]) for n in ("x", "epsilon", "noise"))
    steps_scale = max(np.abs(tensors[f"ddpm.{k}"]).max() for k in (99, 50, 1, 0))
    for k in (99, 50, 1, 0):
        np.testing.assert_allclose(ref.ddpm_step(x, eps, k, betas, noise).numpy(),
                                   tensors[f"ddpm.{k}"], rtol=0,
                                   atol=float64_bound(SCHEDULE_TERMS, steps_scale))


def test_scheduler_golden_file():
    check_or_write(DATA / "scheduler_golden.safetensors", scheduler_golden_tensors(), [
        ("drawn", ["x", "epsilon", "noise"], DRAWN_TERMS),
        ("betas", ["betas"], SCHEDULE_TERMS),
        ("alphas_cumprod", ["alphas_cumprod"], SCHEDULE_TERMS),
        ("posterior_variance", ["posterior_variance"], SCHEDULE_TERMS),
        ("steps", ["ddpm.", "ddim10."], SCHEDULE_TERMS),
    ])


@pytest.mark.parametrize("clip", [True, False])
def test_a_ddpm_step_with_the_true_noise_recovers_the_posterior_mean(clip):
    # With ε̂ the true noise, x̂_0 = x_0 (inside [−1, 1]): the step's mean is μ̃(x_k, x_0).
    betas = ref.squaredcos_cap_v2_betas(K)
    ac = np.cumprod(1 - betas)
    torch.manual_seed(1)
    x0 = torch.rand(2, 16, 4, dtype=torch.float64) * 1.6 - 0.8
    eps = torch.randn_like(x0)
    k = 40
    xk = math.sqrt(ac[k]) * x0 + math.sqrt(1 - ac[k]) * eps
    stepped = ref.ddpm_step(xk, eps, k, betas, torch.zeros_like(x0), clip=clip)
    mean = (math.sqrt(ac[k - 1]) * betas[k] / (1 - ac[k])) * x0 \
        + (math.sqrt(1 - betas[k]) * (1 - ac[k - 1]) / (1 - ac[k])) * xk
    np.testing.assert_allclose(stepped.numpy(), mean.numpy(), rtol=1e-12, atol=1e-13)


def test_the_training_benchmark_times_each_step():
    import bench_diffusion
    config = {"input_dim": 4, "global_cond_dim": 6, "diffusion_step_embed_dim": 8,
              "down_dims": [8, 16], "kernel_size": 3, "n_groups": 4}
    for bf16 in (False, True):
        step = bench_diffusion.TrainingStep(config, batch=4, horizon=8, bf16=bf16)
        before = [p.detach().clone() for p in step.network.parameters()]
        phases = step()
        assert len(phases) == 3 and min(phases) > 0
        assert any(not torch.equal(a, p) for a, p in zip(before, step.network.parameters()))
        # Mixed precision keeps the weights in fp32.
        assert all(p.dtype == torch.float32 for p in step.network.parameters())


def test_the_bf16_step_computes_in_bfloat16():
    import bench_diffusion
    config = {"input_dim": 4, "global_cond_dim": 6, "diffusion_step_embed_dim": 8,
              "down_dims": [8, 16], "kernel_size": 3, "n_groups": 4}
    outputs = []
    for bf16 in (False, True):
        step = bench_diffusion.TrainingStep(config, batch=4, horizon=8, bf16=bf16)
        with torch.no_grad(), torch.autocast("cpu", dtype=torch.bfloat16, enabled=bf16):
            outputs.append(step.network(step.sample, step.steps, step.condition))
    # Same weights (same seed), so only the precision differs: bf16 holds about 3 digits.
    assert outputs[0].dtype == torch.float32 and outputs[1].dtype == torch.bfloat16
    difference = (outputs[0] - outputs[1].float()).abs().max().item()
    assert 0 < difference < 0.1 * outputs[0].abs().max().item()


def test_the_chunk_benchmark_samples_with_every_term():
    import bench_diffusion
    config = {"input_dim": 4, "global_cond_dim": 12, "diffusion_step_embed_dim": 8,
              "down_dims": [8, 16], "kernel_size": 3, "n_groups": 4}
    chunks = []
    for alpha in (0.0, 1.0):
        chunk = bench_diffusion.GuidedChunk(config, environments=3, horizon=8,
                                            observation_steps=2, observation_dim=3,
                                            diffusion_steps=5, weight=2.0, alpha=alpha)
        assert chunk() > 0
        assert chunk.chunk.shape == (3, 8, 4) and torch.isfinite(chunk.chunk).all()
        chunks.append(chunk.chunk)
    # Same network, conditions and noise: α moves the negative guidance from ∅ to g⁻.
    assert not torch.allclose(chunks[0], chunks[1])
