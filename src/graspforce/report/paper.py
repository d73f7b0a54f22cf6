"""Published figures of the paper, for reference beside ours (never used in our numbers).

Source: C. Cloutier and J. Yang, "Grasping Force Optimization Approaches for
Anthropomorphic Hands", ASME J. Mechanisms and Robotics 10(1), 011014, 2018,
doi:10.1115/1.4038684.  Computed in MATLAB (2017) on the authors' machine: the timings
measure another machine, language and solver, so only their ratios are comparable.
"""

from __future__ import annotations

import math

__all__ = [
    "CITATION",
    "CONTACT_NAMES",
    "PAPER_DIFFS",
    "PAPER_FORCES",
    "TABLE3",
    "TABLE3_NOTE",
    "contact_name",
    "exponent_read",
    "paper_norm2",
]

CITATION = (
    "Cloutier & Yang, Grasping Force Optimization Approaches for Anthropomorphic Hands, "
    "ASME J. Mechanisms Robotics 10(1) 011014 (2018), doi:10.1115/1.4038684"
)

#: Table 3: mean and SD of computation time [s] per (variant, model) and grasp, as
#: {(variant, model): {grasp: (mean, sd)}}.  The paper's "Linear n segments" rows give no
#: contact model; they are the hard-finger LP (the paper does not present SF linear).
_T3 = [  # (variant, model, tip mean, tip SD, tripod mean, tripod SD, cylinder mean, SD)
    ("nonlinear", "hard", 0.026, 0.040, 0.030, 0.045, 1.66, 1.18),
    ("nonlinear", "soft", 0.029, 0.020, 0.055, 0.022, 3.08, 1.94),
    ("lmi", "hard", 0.029, 0.040, 0.060, 0.044, 4.63, 2.20),
    ("lmi", "soft", 0.036, 0.020, 0.122, 0.169, 10.7, 3.30),
    ("linear-4", "hard", 0.0091, 0.021, 0.012, 0.025, 0.235, 0.055),
    ("linear-10", "hard", 0.011, 0.024, 0.017, 0.036, 0.716, 0.226),
    ("linear-20", "hard", 0.016, 0.024, 0.052, 0.090, 3.52, 1.31),
]
TABLE3: dict[tuple[str, str], dict[str, tuple[float, float]]] = {
    (v, m): {"tip": (a, b), "tripod": (c, d), "cylinder": (e, f)} for v, m, a, b, c, d, e, f in _T3
}

TABLE3_NOTE = (
    "Paper columns: Cloutier & Yang 2018, Table 3: MATLAB (2017) on the authors' machine, "
    "another machine, language and solver; compare ratios, not absolute times."
)

#: Contact numbering of the paper's grasps (Tables 4-7, as :mod:`graspforce.scenarios` builds them).
CONTACT_NAMES: dict[str, tuple[str, ...]] = {
    "tip": ("thumb", "index"),
    "tripod": ("thumb", "index", "middle"),
    "cylinder": (
        "thumb proximal",
        "thumb distal",
        "index proximal",
        "index middle",
        "index distal",
        "middle proximal",
        "middle middle",
        "middle distal",
        "ring proximal",
        "ring middle",
        "ring distal",
        "little proximal",
        "little distal",
        "palm 1",
        "palm 2",
    ),
}


def contact_name(grasp: str, i: int) -> str:
    """Label of contact i (0-based) of a paper grasp, e.g. ``"2 index"``."""
    names = CONTACT_NAMES.get(grasp, ())
    return f"{i + 1} {names[i]}" if i < len(names) else f"{i + 1}"


# ------------------------------------------------------------ Tables 4-9, as printed
#: Tables 4-7: {table: {"variants": (...), "rows": {(contact, component): (values...)}}},
#: contacts numbered from 1 as printed, components "n", "t", "o", "m" (the paper's Tables
#: 6-7 label the cylinder's components m, f, o, m: read here as n, t, o and, for SF, the
#: torsion m, in that printed order). Values [N] (torsion [N m]) as printed, 3 digits.
_V5 = ("nonlinear", "lmi", "linear-4", "linear-10", "linear-20")
PAPER_FORCES: dict[int, dict] = {
    4: {
        "grasp": "tip", "model": "hard", "variants": _V5,
        "rows": {
            (1, "n"): (0.827, 0.827, 1.29, 0.879, 0.842),
            (1, "t"): (-0.245, -0.245, -0.247, -0.246, -0.246),
            (1, "o"): (0.051, 0.051, -0.050, 0.039, 0.047),
            (2, "n"): (0.827, 0.827, 1.29, 0.879, 0.842),
            (2, "t"): (-0.240, -0.240, -0.238, -0.240, -0.240),
            (2, "o"): (-0.435, -0.435, -0.536, -0.446, -0.438),
        },
    },
    5: {
        "grasp": "tip", "model": "soft", "variants": ("nonlinear", "lmi"),
        "rows": {
            (1, "n"): (0.841, 0.841), (1, "t"): (-0.234, -0.234),
            (1, "o"): (0.047, 0.047), (1, "m"): (0.00099, 0.00099),
            (2, "n"): (0.841, 0.841), (2, "t"): (-0.251, -0.251),
            (2, "o"): (-0.438, -0.438), (2, "m"): (-0.0001, -0.0001),
        },
    },
    6: {
        "grasp": "cylinder", "model": "hard", "variants": _V5,
        "rows": {
            (1, "n"): (6.70, 6.70, 5.01, 3.94, 4.01),
            (1, "t"): (2.44, 2.45, 4.54, 3.80, 3.94),
            (1, "o"): (2.98, 2.99, -0.475, -0.448, -0.460),
            (5, "n"): (6.53, 6.53, 6.92, 6.76, 6.79),
            (5, "t"): (-6.52, -6.52, -6.87, -6.75, -6.79),
            (5, "o"): (-0.270, -0.271, -0.050, 0.028, 0.020),
            (7, "n"): (0.00086, 0.00052, 5.16, 4.91, 4.93),
            (7, "t"): (-0.00039, -0.00044, -5.11, -4.90, -4.92),
            (7, "o"): (0.000016, -0.000025, -0.050, 0.0280, 0.019),
            (8, "n"): (14.8, 14.8, 6.79, 6.57, 6.55),
            (8, "t"): (-14.8, -14.8, -6.67, -6.56, -6.55),
            (8, "o"): (-0.461, -0.466, -0.118, 0.027, 0.0045),
            (11, "n"): (17.8, 17.8, 21.8, 23.7, 23.7),
            (11, "t"): (-17.8, -17.8, -21.7, -23.7, -23.7),
            (11, "o"): (-0.511, -0.510, -0.082, 0.031, 0.018),
            (13, "n"): (6.78, 6.78, 5.58, 5.10, 5.07),
            (13, "t"): (-6.77, -6.78, -5.53, -5.09, -5.07),
            (13, "o"): (-0.194, -0.195, -0.050, 0.028, 0.020),
            (15, "n"): (22.4, 22.4, 27.1, 26.9, 27.0),
            (15, "t"): (22.4, 22.4, 27.0, 27.0, 27.0),
            (15, "o"): (-0.825, -0.823, -0.050, 0.028, 0.0081),
        },
    },
    7: {
        "grasp": "cylinder", "model": "soft", "variants": ("nonlinear", "lmi"),
        "rows": {
            (1, "n"): (6.67, 5.56), (1, "t"): (4.72, 1.85),
            (1, "o"): (0.013, 0.011), (1, "m"): (0.377, 0.665),
            (5, "n"): (10.5, 8.12), (5, "t"): (-10.5, -8.12),
            (5, "o"): (-0.00065, -0.00083), (5, "m"): (-0.046, -0.057),
            (8, "n"): (16.1, 13.4), (8, "t"): (-16.1, -13.4),
            (8, "o"): (-0.003, -0.002), (8, "m"): (-0.054, -0.068),
            (11, "n"): (15.2, 12.7), (11, "t"): (-15.2, -12.7),
            (11, "o"): (-0.00027, -0.00188), (11, "m"): (-0.0483, -0.05974),
            (13, "n"): (2.30, 0.338), (13, "t"): (-2.29, -0.338),
            (13, "o"): (-0.00054, 0.00014), (13, "m"): (-0.020, -0.0049),
            (15, "n"): (25.2, 12.8), (15, "t"): (25.2, 35.9),
            (15, "o"): (-0.0057, -0.0033), (15, "m"): (0.077, 0.155),
        },
    },
}  # fmt: skip

#: Tables 8-9 as printed [%]: {table: {(contact, component): (vs LMI, vs linear 4, 10, 20)}}.
#: The "vs LMI" column prints 1.07 x 10^5 etc.; the evidence (docs/fidelity.md) says these are
#: 10^-5 ... 10^-9 with the minus sign of the exponent lost: PAPER_DIFF_EXPONENT_READ gives
#: the corrected reading.
PAPER_DIFFS: dict[int, dict] = {
    8: {
        "grasp": "tip",
        "rows": {
            (1, "n"): (1.07e5, 38.0, 5.52, 0.902),
            (1, "t"): (6.6e8, 0.288, 0.035, 0.0056),
            (1, "o"): (1.07e5, 38.0, 5.53, 0.903),
            (2, "n"): (1.07e5, 38.0, 5.52, 0.902),
            (2, "t"): (6.7e8, 0.293, 0.035, 0.0057),
            (2, "o"): (1.07e5, 38.0, 5.53, 0.903),
        },
    },
    9: {
        "grasp": "tripod",
        "rows": {
            (1, "n"): (2.71e5, 9.90, 2.38, 3.07),
            (1, "t"): (5.11e8, 0.030, 0.011, 0.0051),
            (1, "o"): (4.28e5, 26.3, 11.6, 8.85),
            (2, "n"): (4.41e5, 26.6, 1.87, 2.41),
            (2, "t"): (7.8e9, 0.0065, 0.0060, 0.0097),
            (2, "o"): (3.72e5, 15.7, 4.27, 7.26),
            (3, "n"): (6.39e5, 10.4, 13.8, 14.4),
            (3, "t"): (4.7e7, 0.287, 0.132, 0.109),
            (3, "o"): (0.00018, 340.6, 71.3, 10.6),
        },
    },
}  # fmt: skip


def exponent_read(value: float) -> float:
    """The corrected reading of a printed "a x 10^k" (k >= 5) cell: a x 10^-k [%].

    Cells below 10^5 are returned unchanged (0.00018 in Table 9 is already small)."""
    if value < 1e5:
        return value
    k = math.floor(math.log10(value))
    return value / 10.0**k * 10.0 ** (-k)


def paper_norm2(table: int, variant: str) -> float:
    """||λ||² [N²] (torsion included, as the paper's objective) of a printed Table 4/5 row."""
    t = PAPER_FORCES[table]
    j = t["variants"].index(variant)
    return float(sum(v[j] ** 2 for v in t["rows"].values()))
