#!/usr/bin/env python3
"""PyTorch, the real client, reads checkpoints t4t wrote (tests/checkpoint/torch_load_test.cpp).

  torch_load_check.py REFERENCE.pth OURS.pth [--half] [--same-keys-as OTHER.pth]

Loads OURS.pth with torch.load (the default unpickler, and weights_only=True, which PyTorch 2.6
makes the default) and checks every tensor against REFERENCE.pth (written by PyTorch): the same
names, shapes and dtypes, and equal values (--half: OURS holds float16 copies of the floating
tensors, equal to REFERENCE's rounded to float16). Prints one JSON line; exit 0 only when all agree.
"""
import json
import sys

import torch


def tensors(obj, prefix=""):
    """Every tensor of a checkpoint, by dotted path (nested dicts, lists and tuples walked)."""
    out = {}
    if isinstance(obj, torch.Tensor):
        out[prefix] = obj
    elif isinstance(obj, dict):
        for k, v in obj.items():
            out.update(tensors(v, f"{prefix}.{k}" if prefix else str(k)))
    elif isinstance(obj, (list, tuple)):
        for i, v in enumerate(obj):
            out.update(tensors(v, f"{prefix}.{i}" if prefix else str(i)))
    return out


def state_dict(obj):
    """The model's state dict of a checkpoint: the object itself, or its state_dict/model entry."""
    if isinstance(obj, dict):
        for key in ("state_dict", "model", "model_state_dict"):
            if key in obj and isinstance(obj[key], dict):
                return obj[key]
    return obj


def main(argv):
    args = [a for a in argv if not a.startswith("--")]
    half = "--half" in argv
    ref_path, ours_path = args[0], args[1]
    ref = tensors(state_dict(torch.load(ref_path, map_location="cpu")))
    ours_obj = torch.load(ours_path, map_location="cpu")
    ours_safe = torch.load(ours_path, map_location="cpu", weights_only=True)  # no arbitrary code
    ours = tensors(state_dict(ours_obj))
    safe = tensors(state_dict(ours_safe))
    problems = []
    if set(ours) != set(ref):
        problems.append({"missing": sorted(set(ref) - set(ours))[:10], "extra": sorted(set(ours) - set(ref))[:10]})
    if set(safe) != set(ours):
        problems.append({"weights_only_differs": sorted(set(safe) ^ set(ours))[:10]})
    checked = 0
    for name in sorted(set(ours) & set(ref)):
        a, r = ours[name], ref[name]
        want = r.half() if half and r.is_floating_point() else r
        if a.dtype != want.dtype or tuple(a.shape) != tuple(want.shape):
            problems.append({"tensor": name, "dtype": str(a.dtype), "shape": list(a.shape),
                             "expected_dtype": str(want.dtype), "expected_shape": list(want.shape)})
        elif not torch.equal(a, want) or not torch.equal(safe[name], want):
            diff = (a.double() - want.double()).abs().max().item() if a.numel() else 0.0
            problems.append({"tensor": name, "max_abs_diff": diff})
        checked += 1
    print(json.dumps({"file": ours_path, "tensors": checked, "problems": problems[:20]}))
    return 0 if not problems and checked > 0 else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
