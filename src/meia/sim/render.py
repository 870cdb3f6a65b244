"""Images for people: depth and segmentation as colour PNGs."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def depth_to_rgb(depth: np.ndarray, max_m: float = 12.0) -> np.ndarray:
    """Near = bright, far = dark; holes (0) black."""
    d = np.clip(depth / max_m, 0.0, 1.0)
    img = (255 * (1.0 - d)).astype(np.uint8)
    img[depth <= 0] = 0
    return np.repeat(img[:, :, None], 3, axis=2)


def segmentation_to_rgb(seg: np.ndarray) -> np.ndarray:
    """A fixed pseudo-random colour per object id; no object = black."""
    ids = seg.astype(np.int64)
    rgb = np.stack([(ids * 97 + 31) % 251, (ids * 57 + 101) % 241, (ids * 181 + 7) % 239], axis=-1).astype(np.uint8)
    rgb[seg < 0] = 0
    return rgb


def save_observation(obs, out_dir: Path, stem: str) -> list[str]:
    """Write an observation's modalities as PNGs; returns the file names."""
    from PIL import Image

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    files = []
    for suffix, img in (("rgb", obs.rgb), ("depth", depth_to_rgb(obs.depth)),
                        ("seg", None if obs.segmentation is None else segmentation_to_rgb(obs.segmentation))):
        if img is None:
            continue
        name = f"{stem}_{suffix}.png"
        Image.fromarray(img).save(out_dir / name)
        files.append(name)
    return files
