"""Golden files of the baselines for the Rust tests (tests/baselines.rs), from baselines_reference
and scipy:

- tests/data/ibc_golden.safetensors: a small IbcEnergy in float64 (`param.<state_dict name>`),
  observations, goals, a positive and its negatives, the logits, the InfoNCE loss and its
  gradient with respect to every parameter (`grad.<name>`);
- tests/data/cbet_golden.safetensors: a small BetGpt in float64, observation windows, goals,
  actions and bin centres, the logits and offsets, the focal + offset loss, the true bins and
  every parameter's gradient;
- tests/data/kmeans_golden.safetensors: points, the initial centres and what scipy's Lloyd
  iterations (`scipy.cluster.vq.kmeans2`, minit="matrix") make of them.

Each file is written when missing or when LEGIBLE_REGENERATE_GOLDEN=1; otherwise the test checks
that the committed file is what this code produces on this machine, to the precision the
arithmetic has (golden.py: terms × ε × each family's scale).
"""

import numpy as np
import torch
from scipy.cluster.vq import kmeans2

import baselines_reference as ref
from golden import DATA, check_or_write, network_terms
from test_diffusion_reference import DRAWN_TERMS, float64  # noqa: F401 (a fixture)


def model_families(tensors: dict, positions: int, outputs: list) -> list:
    """The drawn inputs and weights; each output its own family; the gradients one family
    against the model's largest; terms from the model's layers (golden.network_terms)."""
    weights = [v for n, v in tensors.items() if n.startswith("param.")]
    terms = network_terms(weights, positions)
    computed = {member for _, members in outputs for member in members}
    drawn = [n for n in tensors if n not in computed and not n.startswith("grad.")]
    return ([("drawn", drawn, DRAWN_TERMS)]
            + [(name, members, terms) for name, members in outputs]
            + [("gradients", ["grad."], terms)])


def perturbed(model, seed):
    """Every parameter drawn anew (biases and LayerNorms too, so a missed one shows)."""
    generator = torch.Generator().manual_seed(seed)
    with torch.no_grad():
        for parameter in model.parameters():
            parameter.copy_(0.3 * torch.randn(parameter.shape, generator=generator))
    return generator


def with_gradients(model, loss):
    loss.backward()
    tensors = {}
    for name, parameter in model.named_parameters():
        tensors[f"param.{name}"] = parameter.detach().clone()
        tensors[f"grad.{name}"] = parameter.grad.detach().clone()
    return tensors


def ibc_golden_tensors() -> dict:
    model = ref.IbcEnergy(in_channels=2 * 2 * 3 + 1 * 2, width=16)
    generator = perturbed(model, 11)
    model.eval()
    draw = lambda *shape: torch.rand(shape, generator=generator) * 2 - 1
    obs, goal = draw(3, 2, 3), draw(3, 3)
    positive, negatives = draw(3, 1, 2), draw(3, 5, 1, 2)
    logits = model(obs, goal, torch.cat([positive.unsqueeze(1), negatives], dim=1))
    loss = ref.info_nce(model, obs, goal, positive, negatives)
    tensors = with_gradients(model, loss)
    tensors.update(obs=obs, goal=goal, positive=positive, negatives=negatives,
                   logits=logits.detach(), loss=loss.detach().reshape(1))
    return tensors


def test_ibc_golden_file(float64):
    tensors = ibc_golden_tensors()
    assert tensors["logits"].shape == (3, 6)
    # InfoNCE's loss is logsumexp(logits) − logit₀: held to the logits' scale with them.
    # Positions: 3 examples × 6 samples, what the weights' gradients sum over.
    check_or_write(DATA / "ibc_golden.safetensors", tensors,
                   model_families(tensors, 3 * 6, [("logits", ["logits", "loss"])]))


def test_info_nce_is_the_cross_entropy_written_out(float64):
    tensors = ibc_golden_tensors()
    logits = tensors["logits"]
    expected = (torch.logsumexp(logits, dim=1) - logits[:, 0]).mean()
    assert torch.allclose(tensors["loss"][0], expected)


def cbet_golden_tensors() -> dict:
    model = ref.BetGpt(input_dim=3, action_dim=2, bins=4, width=8, heads=2, layers=2, window=3)
    generator = perturbed(model, 12)
    model.eval()
    draw = lambda *shape: torch.rand(shape, generator=generator) * 2 - 1
    obs, goal, actions, centers = draw(2, 3, 3), draw(2, 3), draw(2, 3, 2), draw(4, 2)
    logits, offsets = model(obs, goal)
    loss, bins = ref.bet_loss(model, obs, goal, actions, centers, gamma=2.0, offset_scale=10.0)
    tensors = with_gradients(model, loss)
    tensors.update(obs=obs, goal=goal, actions=actions, centers=centers,
                   logits=logits.detach(), offsets=offsets.detach(),
                   loss=loss.detach().reshape(1), bins=bins)
    return tensors


def test_cbet_golden_file(float64):
    tensors = cbet_golden_tensors()
    assert tensors["offsets"].shape == (2, 3, 4, 2)
    # Positions: 2 windows × (3 + 3) tokens, goal and observations.
    check_or_write(DATA / "cbet_golden.safetensors", tensors, model_families(
        tensors, 2 * 6, [("logits", ["logits"]), ("offsets", ["offsets"]), ("loss", ["loss"])]))


def test_the_goal_tokens_come_first_and_the_mask_is_causal(float64):
    model = ref.BetGpt(input_dim=3, action_dim=2, bins=4, width=8, heads=2, layers=2, window=3)
    perturbed(model, 13)
    model.eval()
    obs, goal = torch.rand(1, 3, 3), torch.rand(1, 3)
    logits, _ = model(obs, goal)
    changed = obs.clone()
    changed[0, 2] += 1.0
    later, _ = model(changed, goal)
    # Changing the last observation moves only the last position's prediction.
    assert torch.allclose(logits[0, :2], later[0, :2])
    assert not torch.allclose(logits[0, 2], later[0, 2])
    other, _ = model(obs, goal + 1.0)
    assert not torch.allclose(logits[0, 0], other[0, 0])


def kmeans_golden_tensors() -> dict:
    rng = np.random.default_rng(5)
    blobs = [(-0.6, 0.4), (0.5, 0.5), (0.0, -0.7)]
    points = np.concatenate([rng.normal(c, 0.12, size=(40, 2)) for c in blobs])
    initial = points[[0, 1, 2]]  # three points of the first blob: Lloyd's has work to do
    centers, labels = kmeans2(points, initial.copy(), iter=50, minit="matrix")
    return {"points": points, "initial": initial, "centers": centers,
            "labels": labels.astype(np.int64)}


def test_kmeans_golden_file():
    tensors = kmeans_golden_tensors()
    # Lloyd's moved the centres off the first blob onto the three blobs.
    assert sorted(np.bincount(tensors["labels"]).tolist()) == [40, 40, 40]
    # A centre is the mean of at most the 120 points: 120 terms at the points' scale.
    check_or_write(DATA / "kmeans_golden.safetensors", tensors,
                   [("points", ["points", "initial"], DRAWN_TERMS),
                    ("centers", ["centers"], len(tensors["points"]))])
