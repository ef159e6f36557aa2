"""A flow estimator in Python for FlowCalib's `python` flow plugin (docs/PYTHON.md):
point-to-point ICP with brute-force nearest neighbours in numpy, every source point's flow
that of the rigid motion found. Small and slow: a template to start from, not a rival to
the `icp` plugin. Parameters (the experiment's `flow.params` besides module and class):
iterations, samples (source points matched), radius (m), seed."""
import numpy as np


def rigid_fit(src, dst):
    """The 4x4 rigid motion T with dst ~ T src (Kabsch)."""
    cs, cd = src.mean(axis=0), dst.mean(axis=0)
    u, _, vt = np.linalg.svd((src - cs).T @ (dst - cd))
    d = np.sign(np.linalg.det(vt.T @ u.T))
    rotation = vt.T @ np.diag([1.0, 1.0, d]) @ u.T
    motion = np.eye(4)
    motion[:3, :3], motion[:3, 3] = rotation, cd - rotation @ cs
    return motion


class NearestNeighbourFlow:
    def __init__(self, params):
        self.iterations = int(params.get("iterations", 15))
        self.samples = int(params.get("samples", 400))
        self.radius = float(params.get("radius", 1.0))
        self.seed = int(params.get("seed", 0))

    def estimate(self, source, target, hint):
        # Drawn from the pair's sizes, not from a stream: the same pair gives the same flow
        # whichever worker and in whatever order it comes.
        rng = np.random.default_rng([self.seed, len(source), len(target)])
        picked = source[rng.choice(len(source), min(self.samples, len(source)), replace=False)]
        candidates = target[rng.choice(len(target), min(8 * self.samples, len(target)), replace=False)]
        motion = np.eye(4) if hint is None else np.array(hint)
        squared = (candidates ** 2).sum(axis=1)
        for _ in range(self.iterations):
            moved = picked @ motion[:3, :3].T + motion[:3, 3]
            # |m - c|^2 = |m|^2 + |c|^2 - 2 m.c: one matrix product (BLAS) for all pairs
            d2 = (moved ** 2).sum(axis=1)[:, None] + squared[None, :] - 2.0 * moved @ candidates.T
            nearest = d2.argmin(axis=1)
            close = d2[np.arange(len(moved)), nearest] < self.radius ** 2
            if close.sum() < 3:
                break
            motion = rigid_fit(picked[close], candidates[nearest[close]])
        return source @ motion[:3, :3].T + motion[:3, 3] - source, motion
