"""A detector in Python for FlowCalib's `python` detector plugin (docs/PYTHON.md): four
logistic regressions in numpy (misaligned at all, and per axis roll, pitch, yaw) over the
`motion_cues` block, fitted by Newton's method with an L2 penalty. Small: a template to start
from, not a rival to `motion_geometry`. Parameters (the experiment's `detector.params`
besides module and class): l2 (the penalty), steps (Newton steps)."""
import json
import pathlib

import numpy as np

OUTPUTS = ("misaligned", "roll", "pitch", "yaw")


def inputs(sample):
    """The 9 cues (motion_cues_features.cpp lists them) and the |angle| of each of its six
    angle cues, weighted by their evidence (the cue's weight over one plus it)."""
    cues = sample["features"]["motion_cues"][0].astype(np.float64)
    angles = cues[[0, 1, 3, 4, 6, 7]]
    weights = cues[[2, 2, 5, 5, 8, 8]]
    return np.concatenate([cues, np.abs(angles) * weights / (1.0 + weights), [1.0]])


def fit_logistic(x, y, l2, steps):
    """Weights w of P(y) = sigmoid(x w), by Newton steps on the penalised log-likelihood."""
    w = np.zeros(x.shape[1])
    penalty = l2 * np.eye(x.shape[1])
    penalty[-1, -1] = 0.0  # the intercept is not shrunk
    for _ in range(steps):
        p = 1.0 / (1.0 + np.exp(-x @ w))
        gradient = x.T @ (p - y) + penalty @ w
        hessian = (x * (p * (1 - p))[:, None]).T @ x + penalty
        w -= np.linalg.solve(hessian, gradient)
    return w


class CueLogistic:
    features = ["motion_cues"]  # the feature blocks it reads: list motion_cues in `features`

    def __init__(self, params):
        self.l2 = float(params.get("l2", 1.0))
        self.steps = int(params.get("steps", 25))
        self.weights = None

    def fit(self, train, validation, context):
        x = np.stack([inputs(s) for s in train])
        self.mean, self.scale = x[:, :-1].mean(axis=0), x[:, :-1].std(axis=0) + 1e-9
        x = self.standardised(x)
        truths = [s["truth"] for s in train]
        labels = np.array([[t["misaligned"], *t["perturbed"]] for t in truths], dtype=np.float64)
        self.weights = np.stack([fit_logistic(x, labels[:, k], self.l2, self.steps) for k in range(4)])
        model = {"mean": self.mean.tolist(), "scale": self.scale.tolist(), "weights": self.weights.tolist()}
        (pathlib.Path(context["output_dir"]) / "cue_logistic.json").write_text(json.dumps(model))
        context["log"](f"  cue_logistic: fitted on {len(train)} samples")

    def standardised(self, x):
        x = x.copy()
        x[:, :-1] = (x[:, :-1] - self.mean) / self.scale
        return x

    def predict(self, sample):
        if self.weights is None:
            raise RuntimeError("predict before fit")
        p = 1.0 / (1.0 + np.exp(-self.standardised(inputs(sample)[None]) @ self.weights.T))[0]
        return {"p_global": p[0], "p_axis": p[1:]}
