#!/usr/bin/env python3
"""Writes the seeds of fuzz/solver_fuzzer.cc into fuzz/seeds/solver/.

    python3 fuzz/make_solver_seeds.py

The byte format is documented at the top of fuzz/solver_fuzzer.cc. Seeds named
regression_* reproduce findings (docs/hardening.md); keep them when editing.
"""
import math
import os

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "seeds", "solver")

EDGE, VERTEX, PRIOR, FIX = 0, 1, 2, 3
UNIT_INFORMATION = 30  # 10^(10 * 30 - 300) = 1
INITIALIZATIONS = ["default", "measurements", "odometry", "chordal", "input"]
LOSSES = ["huber", "cauchy", "soft_l1", "arctan", "tukey", "geman_mcclure"]


def header(dimension, initialization="default", loss="huber", vertices=4):
    flags = (1 if dimension == 3 else 0)
    flags |= INITIALIZATIONS.index(initialization) << 1
    flags |= LOSSES.index(loss) << 4
    return bytes([flags, vertices - 2])


def translation(x):
    """(kind, value) of a translation in [-1, 1) (kind 0: scale 1)."""
    return bytes([0, max(0, min(255, 128 + round(x * 128)))])


def angle(a):
    return bytes([0, max(0, min(255, 128 + round(a / math.pi * 128)))])


def motion(t, a, axis=(0, 0, 127), raw_t=None, raw_a=None):
    out = raw_t if raw_t is not None else b"".join(translation(x) for x in t)
    out += raw_a if raw_a is not None else angle(a)
    return out + bytes(v & 0xFF for v in axis)


def edge(i, j, t=(1.0, 0.0, 0.0), a=0.0, exponent=UNIT_INFORMATION, shape=1,
         **kwargs):
    return bytes([EDGE, i, j]) + motion(t, a, **kwargs) + bytes([exponent,
                                                                shape])


def vertex(i, t, a):
    return bytes([VERTEX, i]) + motion(t, a)


def prior(i, t, a, exponent=UNIT_INFORMATION, shape=1):
    return bytes([PRIOR, i]) + motion(t, a) + bytes([exponent, shape])


def fix(i):
    return bytes([FIX, i])


def square(exponents=(UNIT_INFORMATION,) * 5):
    """A noisy square 0-1-2-3 with a diagonal: two independent cycles."""
    q = math.pi / 2
    return (edge(0, 1, (0.99, 0.01, 0), q + 0.01, exponents[0]) +
            edge(1, 2, (1.0, -0.02, 0), q - 0.02, exponents[1]) +
            edge(2, 3, (0.98, 0.0, 0.01), q, exponents[2]) +
            edge(3, 0, (1.0, 0.01, 0), q + 0.01, exponents[3]) +
            edge(0, 2, (0.99, 0.99, 0), math.pi - 0.02, exponents[4]))


SEEDS = {
    "square_2d": header(2) + square(),
    "square_3d": header(3, "chordal", "cauchy") + square(),
    "square_2d_input": header(2, "input", "geman_mcclure") + square() +
    b"".join(vertex(i, (0.1 * i, 0.2, 0), 0.3 * i) for i in range(4)),
    # Fuzzer finding 1: one edge of information 1e-300 (exponent 0) made CB
    # exit with "non-finite linearization" in 2D only.
    "regression_tiny_information_2d":
    header(2) + square((UNIT_INFORMATION, UNIT_INFORMATION, 0,
                        UNIT_INFORMATION, UNIT_INFORMATION)),
    "tiny_information_3d":
    header(3) + square((UNIT_INFORMATION, UNIT_INFORMATION, 0,
                        UNIT_INFORMATION, UNIT_INFORMATION)),
    "huge_information_2d": header(2, "odometry") + square((60,) * 5),
    # Rotations at and next to pi, translations of 1e6, a parallel pair, a
    # reversed edge and a self-loop.
    "near_pi_large_translation_3d":
    header(3, "odometry", "tukey", 5) +
    edge(0, 1, raw_t=bytes([255, 0, 0, 0, 0, 0]), raw_a=bytes([6, 1])) +
    edge(1, 2, raw_t=bytes([254, 0, 5, 200, 0, 0]), raw_a=bytes([4, 8]),
         axis=(50, 50, 0)) +
    edge(2, 3, raw_a=bytes([5, 12]), axis=(0, 127, 0)) +
    edge(3, 0, raw_a=bytes([7, 9])) +
    edge(1, 0, (-1.0, 0.0, 0.0), math.pi) +
    edge(1, 0, (-0.9, 0.0, 0.0), -math.pi + 1e-3) +
    edge(2, 2, (0.1, 0.0, 0.0), 0.1) +
    edge(3, 4, (0.5, 0.5, 0.0), 3.0),
    "disconnected_2d": header(2, vertices=6) + square() + edge(4, 5),
    # GPS-like priors close cycles through the world frame; a stiff and a
    # tiny one.
    "priors_2d": header(2) + square() + prior(0, (0.0, 0.0, 0), 0.0) +
    prior(2, (0.98, 1.0, 0), math.pi - 0.01, exponent=35) +
    prior(3, (0.0, 0.99, 0), -math.pi / 2, exponent=0),
    "priors_3d": header(3) + square() + prior(1, (0.99, 0.0, 0), 1.57) +
    prior(2, (0.98, 1.0, 0), math.pi - 0.01),
    # FIX of two vertices with input poses, and one without (rejected).
    "fix_2d_input": header(2, "input") + square() + vertex(0, (0, 0, 0), 0) +
    vertex(1, (1, 0, 0), 1.57) + vertex(2, (1, 1, 0), 3.14) +
    vertex(3, (0, 1, 0), -1.57) + fix(0) + fix(2),
    "fix_3d_missing_pose": header(3) + square() + vertex(1, (1, 0, 0), 1.5) +
    fix(1) + fix(3) + prior(0, (0.0, 0.0, 0), 0.0),
}


def main():
    os.makedirs(OUT, exist_ok=True)
    for name, data in SEEDS.items():
        with open(os.path.join(OUT, name + ".bin"), "wb") as f:
            f.write(data)
    print("wrote %d seeds to %s" % (len(SEEDS), OUT))


if __name__ == "__main__":
    main()
