"""A planar two-finger tendon gripper with a distal spring (test helper, not library code).

Each finger has two hinge joints about its own axis (+z on the right finger, -z on the
mirrored left one) and touches the object (centre at the origin) once, on its distal link, at
c = (+-a, 0, 0) with the normal into the object, tangent t = +y.  Its proximal joint sits
l1 below the contact (at c - (0, l1, 0)) and its distal joint l2 below it, both directly under
c, so a contact force with normal component n [N] makes the joint torques

    tau_1 = l1 n,   tau_2 = l2 n                                   [N m]

(tangential forces pass through the joints' vertical line: no torque about z).  ONE tendon
drives both joints with moment arms (r1, r2) (A = [[r1], [r2]] per finger, tension u [N]),
and a torsion spring on the distal joint gives tau_0 = (0, s).  Then
J^T lambda = A u + tau_0 reads l1 n = r1 u, l2 n = r2 u + s, so

    n* = r1 s / (r1 l2 - r2 l1),   u* = l1 n* / r1

whatever the load: the mechanism fixes the grip.  Under a load W along -y the object's
equilibrium gives each contact l_t = W / 2 (force and moment balance of the mirrored pair),
so the load is held exactly when W / 2 <= mu n*, with ||lambda||^2 = 2 (n*^2 + W^2 / 4).

``l1_left`` gives the left finger its own proximal depth (a posture off the symmetry): the
two fingers' mechanisms then fix two different grips n_i* = r1 s / D_i, D_i = r1 l2 - r2 l1_i,
for the one squeeze n the object allows.  With N_i = (r2, -r1) / |r| the unreachable torque
of finger i is N_i^T (tau_i - tau_0) = D_i (n_i* - n) / |r|, so an actuation tolerance e
allows |n - n_i*| <= e |r| / |D_i| per finger: the least squeeze is the larger lower end.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

import graspforce as gf


@dataclass
class TendonGripper:
    problem: gf.ForceProblem
    grip: float  # n* [N]
    tension: float  # u* [N]


def tendon_gripper(
    a=0.02, l1=0.08, l2=0.03, r1=0.01, r2=0.008, s=-0.05, mu=0.5, u_max=np.inf,
    l1_left=None, tolerance=0.0,
) -> TendonGripper:  # fmt: skip
    contacts = [
        gf.Contact((a, 0, 0), (-1, 0, 0), mu, tangent=(0, 1, 0)),
        gf.Contact((-a, 0, 0), (1, 0, 0), mu, tangent=(0, 1, 0)),
    ]
    grasp = gf.Grasp(contacts)
    J = np.zeros((6, 4))
    depths = ((l1, l2), (l1 if l1_left is None else l1_left, l2))
    for i, (c, axis) in enumerate(zip(((a, 0, 0), (-a, 0, 0)), (1.0, -1.0))):
        z = np.array([0.0, 0.0, axis])
        for j, depth in enumerate(depths[i]):
            r = np.array(c) - (np.array(c) - np.array([0.0, depth, 0.0]))  # c - p_j
            # tau_j = z . (r x f) = (z x r) . f, f = frame @ lambda_i
            J[3 * i : 3 * i + 3, 2 * i + j] = grasp.frames[i].T @ np.cross(z, r)
    A = np.zeros((4, 2))
    A[0:2, 0] = A[2:4, 1] = (r1, r2)
    act = gf.Actuation(A, [0.0, 0.0], [u_max, u_max], offset=[0.0, s, 0.0, s], tolerance=tolerance)
    grip = r1 * s / (r1 * l2 - r2 * l1)
    return TendonGripper(gf.ForceProblem(grasp, jacobian=J, actuation=act), grip, l1 * grip / r1)
