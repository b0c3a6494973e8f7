"""Golden files at the precision their arithmetic has, not the bits one CPU gave (issue #28).

A float64 value that `terms` rounded operations computed from values of magnitude `scale`
differs between two correct implementations (another CPU's kernels, another thread count,
another summation order) by at most about terms × ε × scale: Higham, *Accuracy and Stability
of Numerical Algorithms* (2002), §3.1, |fl(Σ xᵢ) − Σ xᵢ| ≤ γₙ Σ |xᵢ|, γₙ = nε / (1 − nε).
`scale` is a family's: the largest |value| of every tensor computed the same way (all of a
network's gradients together), so that a value which is zero in exact arithmetic is held to the
family's rounding noise, never to its own. The Rust side (tests/common/golden.rs) compares its
results with the same files by the same bound.

A golden file is written when missing or when LEGIBLE_REGENERATE_GOLDEN=1; otherwise
`check_or_write` checks that the committed file is what this machine's code produces, family by
family: integer tensors exactly, float tensors to their family's bound.
"""

import os
from pathlib import Path

import numpy as np
import torch

import diffusion_reference as ref

DATA = Path(__file__).resolve().parent.parent / "tests" / "data"
REGENERATE = os.environ.get("LEGIBLE_REGENERATE_GOLDEN") == "1"
EPSILON = float(np.finfo(np.float64).eps)


def float64_bound(terms: float, scale: float) -> float:
    """The bound of a float64 kernel: terms × ε × scale."""
    return terms * EPSILON * scale


def network_terms(weights, positions: int) -> float:
    """Terms of one value of a network's forward and backward pass: 2 × layers × the widest
    reduction, each weight (`[out, in, ...]`) a layer, its fan-in (in × kernel) a reduction, and
    `positions` (batch × time steps, what a weight's gradient sums over) another."""
    shapes = [tuple(w.shape) for w in weights if len(w.shape) >= 2]
    widest = max([positions] + [int(np.prod(shape[1:])) for shape in shapes])
    return 2.0 * len(shapes) * widest


def as_array(value):
    return value.detach().numpy() if isinstance(value, torch.Tensor) else np.asarray(value)


def family_errors(stored: dict, tensors: dict, families: list) -> list:
    """For each family `(name, members, terms)` (members: tensor names, or prefixes ending in
    '.'), its worst (tensor, max |ours − stored|) and its bound terms × ε × the family's largest
    |stored value|. Every float tensor must be in exactly one family."""
    floats = {n for n, v in tensors.items() if np.issubdtype(as_array(v).dtype, np.floating)}

    def members_of(members):
        return [n for n in sorted(floats)
                if any(n == m or (m.endswith(".") and n.startswith(m)) for m in members)]
    claimed = [n for _, members, _ in families for n in members_of(members)]
    assert sorted(claimed) == sorted(floats), f"families {sorted(claimed)} vs floats {sorted(floats)}"
    errors = []
    for family, members, terms in families:
        names = members_of(members)
        scale = max(float(np.abs(stored[n]).max()) for n in names)
        worst = max(((float(np.abs(as_array(tensors[n]) - stored[n]).max()), n) for n in names))
        errors.append({"family": family, "tensor": worst[1], "difference": worst[0],
                       "bound": float64_bound(terms, scale)})
    return errors


def check_or_write(path: Path, tensors: dict, families: list) -> list:
    """Writes `tensors` to `path` when missing or regenerating; else compares them with the
    file (`family_errors`), integer tensors exactly, and returns the families' errors."""
    if REGENERATE or not path.exists():
        path.parent.mkdir(parents=True, exist_ok=True)
        ref.save_safetensors(str(path), tensors)
        return []
    stored = ref.load_safetensors(str(path))
    assert sorted(stored) == sorted(tensors)
    for name, value in tensors.items():
        value = as_array(value)
        assert stored[name].shape == value.shape, name
        if not np.issubdtype(value.dtype, np.floating):
            np.testing.assert_array_equal(stored[name], value, err_msg=name)
    errors = family_errors(stored, tensors, families)
    for error in errors:
        print(f"{path.name}: {error}")
        assert error["difference"] <= error["bound"], f"{path.name}: {error}"
    return errors
