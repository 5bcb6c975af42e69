"""Connected regions of a boolean grid (4-neighbour), by label propagation with pointer jumping."""
import numpy as np


def label_regions(mask) -> np.ndarray:
    """Labels (same shape): -1 outside, else the flat index of the region's smallest cell."""
    mask = np.asarray(mask, dtype=bool)
    ny, nx = mask.shape
    big = mask.size
    idx = np.arange(big).reshape(ny, nx)
    lab = np.where(mask, idx, big)
    while True:
        new = lab.copy()
        # pull the smaller label from each neighbour inside the mask
        np.minimum(new[1:, :], np.where(mask[:-1, :], lab[:-1, :], big), out=new[1:, :])
        np.minimum(new[:-1, :], np.where(mask[1:, :], lab[1:, :], big), out=new[:-1, :])
        np.minimum(new[:, 1:], np.where(mask[:, :-1], lab[:, :-1], big), out=new[:, 1:])
        np.minimum(new[:, :-1], np.where(mask[:, 1:], lab[:, 1:], big), out=new[:, :-1])
        new = np.where(mask, new, big)
        flat = new.ravel()
        inside = flat < big
        flat[inside] = flat[flat[inside]]  # jump to the label's own label: halves the rounds
        if np.array_equal(new, lab):
            break
        lab = new
    return np.where(mask, lab, -1)


def count_regions(mask, min_cells: int = 1) -> int:
    """Regions of at least min_cells cells (smaller ones are specks of a sampled map)."""
    lab = label_regions(mask)
    _, sizes = np.unique(lab[lab >= 0], return_counts=True)
    return int(np.sum(sizes >= min_cells))
