"""A torch device string checked before anything is built: a clear error, never a torch traceback."""
from __future__ import annotations


def check_device(device: str) -> str:
    """``device`` if torch can use it here; else a ``ValueError`` saying why (no CUDA, bad index, bad name)."""
    import torch
    try:
        d = torch.device(device)
    except (RuntimeError, TypeError) as e:
        raise ValueError(f"--device {device!r} is not a torch device ({e}); use cpu or cuda[:N]") from None
    if d.type == "cuda":
        if not torch.cuda.is_available():
            raise ValueError(f"--device {device!r}: this torch build or machine has no CUDA; use --device cpu")
        if d.index is not None and d.index >= torch.cuda.device_count():
            raise ValueError(f"--device {device!r}: only {torch.cuda.device_count()} CUDA device(s) here")
    elif d.type != "cpu":
        raise ValueError(f"--device {device!r}: only cpu and cuda are supported")
    return device
