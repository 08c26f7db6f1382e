"""Which candidates the channels present can separate on a record's maneuver, from the library
alone (before any fit, no measured output used).

Each candidate's signature is its model run at its signature size (the workflow's:
the reference size or twice the detection threshold) minus the baseline, on the
record's inputs, per channel; what a sensor's scale and bias could take up is removed, and each
channel is normalized by its span (the gap metric's units). For a pair (k, j) the *remaining
fraction* is the share of k's signature that j, scaled by the best factor, cannot reproduce:

    rem(k | j) = min_a |S_k - a S_j|^2 / |S_k|^2.

At a magnitude m times the detection threshold the part of k that j leaves is m * rem(k | j)
thresholds, so k and j are called separable at m = 3 (the middle of the suite's 0.5-5x) when
rem > 1/3 both ways; a candidate is detectable on the maneuver when its signature stands out
at all (its excess at the signature size is above the threshold). Inseparable pairs join
ambiguity groups (connected components). For an inseparable pair the channels the model has
but the record lacks are tried one by one: the first that would separate the pair is named.
"""
from __future__ import annotations

import numpy as np

from .fitting import calibrated_part

MAGNITUDE = 3.0


def _vectors(case, base_y, sig_y, channels, spans):
    p = case.problem
    parts = []
    for c in channels:
        k = p.masks[c] if c in p.masks else np.ones(len(p.t), bool)
        s = calibrated_part((np.asarray(sig_y[c]) - np.asarray(base_y[c]))[k],
                            np.asarray(base_y[c])[k])
        parts.append(s / (spans[c] * np.sqrt(max(k.sum(), 1)) * np.sqrt(len(channels))))
    return np.concatenate(parts) if parts else np.zeros(0)


def remaining(a, b) -> float:
    na = float(a @ a)
    nb = float(b @ b)
    if na <= 0:
        return 0.0
    if nb <= 0:
        return 1.0
    return max(0.0, 1.0 - float(a @ b) ** 2 / (na * nb))


def table(cases, base_outs, sig_outs: dict, threshold: float) -> dict:
    """The isolability table (module doc). ``base_outs``: per case the baseline outputs;
    ``sig_outs``: candidate key -> per case the outputs at the signature size."""
    keys = [k for k in sig_outs if all(o is not None for o in sig_outs[k])]
    present = {}
    extra_channels = []
    for ci, case in enumerate(cases):
        p = case.problem
        spans = dict(p.spans)
        for c in case.channels:
            if c not in spans and base_outs[ci].get(c) is not None:
                v = np.asarray(base_outs[ci][c])
                spans[c] = max(float(np.ptp(v)), 1e-12)
                if c not in extra_channels:
                    extra_channels.append(c)
        present[ci] = spans
    vec = {}
    excess = {}
    for k in keys:
        vs = [_vectors(case, base_outs[ci], sig_outs[k][ci], case.problem.channels, present[ci])
              for ci, case in enumerate(cases)]
        vec[k] = np.concatenate(vs) / np.sqrt(len(cases))
        excess[k] = float(vec[k] @ vec[k])
    rem = {k: {j: remaining(vec[k], vec[j]) for j in keys if j != k} for k in keys}
    detectable = {k: excess[k] > threshold for k in keys}
    pairs, sep_channels = [], {}
    for i, k in enumerate(keys):
        for j in keys[i + 1:]:
            r = min(rem[k][j], rem[j][k])
            if detectable[k] and detectable[j] and r * MAGNITUDE <= 1.0:
                pairs.append([k, j, round(r, 4)])
                sep_channels[f"{k} | {j}"] = _separating(cases, base_outs, sig_outs, k, j,
                                                         extra_channels, present)
    groups = _components([k for k in keys if detectable[k]], pairs)
    return {"magnitude_over_threshold": MAGNITUDE, "candidates": keys,
            "excess_at_reference": excess, "detectable": detectable,
            "remaining_fraction": rem, "inseparable_pairs": pairs, "groups": groups,
            "separating_channels": sep_channels}


def _separating(cases, base_outs, sig_outs, k, j, extra, spans) -> list:
    out = []
    for c in extra:
        if not all(c in base_outs[ci] and base_outs[ci][c] is not None for ci in range(len(cases))):
            continue
        vk, vj = [], []
        for ci, case in enumerate(cases):
            chans = list(case.problem.channels) + [c]
            vk.append(_vectors(case, base_outs[ci], sig_outs[k][ci], chans, spans[ci]))
            vj.append(_vectors(case, base_outs[ci], sig_outs[j][ci], chans, spans[ci]))
        a, b = np.concatenate(vk), np.concatenate(vj)
        if min(remaining(a, b), remaining(b, a)) * MAGNITUDE > 1.0:
            out.append(c)
    return out


def _components(nodes, pairs) -> list:
    parent = {n: n for n in nodes}

    def root(n):
        while parent[n] != n:
            parent[n] = parent[parent[n]]
            n = parent[n]
        return n

    for a, b, _ in pairs:
        if a in parent and b in parent:
            parent[root(a)] = root(b)
    groups = {}
    for n in nodes:
        groups.setdefault(root(n), []).append(n)
    return [g for g in groups.values()]


def group_of(tab: dict, key: str) -> list:
    for g in tab.get("groups", []):
        if key in g:
            return list(g)
    return [key]
