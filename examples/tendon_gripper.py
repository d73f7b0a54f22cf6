"""An underactuated tendon gripper: one tendon per finger, a spring, and a grip the mechanism fixes.

Two planar fingers of two hinge joints each hold a small object between their distal links.
One tendon drives both joints of a finger (moment arms r1, r2 [m]: A = [[r1], [r2]]) and a
torsion spring on the distal joint adds tau_0 = (0, s) [N m], so

    J^T lambda = A u + tau_0,     0 <= u <= u_max   (tendon tension u [N])

leaves one joint torque per finger that the tendon cannot make: the grip force is fixed by
the mechanism, n* = r1 s / (r1 l2 - r2 l1), whatever the load.  The script prints the
optimum against that hand computation, the capacity along -y (mu n* per finger), the
verdict on a load beyond it (infeasible, with a Farkas ray that holds) and what a tendon too
weak for the spring does.

Run:  python examples/tendon_gripper.py
"""

import numpy as np

import graspforce as gf

A_HALF, L1, L2 = 0.02, 0.08, 0.03  # object half width, proximal / distal joint depth [m]
R1, R2 = 0.01, 0.008  # tendon moment arms at the proximal / distal joint [m]
SPRING = -0.05  # distal spring torque at the posture [N m]
MU = 0.5


def gripper(u_max: float = np.inf) -> gf.ForceProblem:
    """The two-finger problem: contacts at (+-a, 0, 0), both joints of a finger right below
    its contact (tau_j = depth_j * normal force), one tendon and one spring per finger."""
    contacts = [
        gf.Contact((A_HALF, 0, 0), (-1, 0, 0), MU, tangent=(0, 1, 0)),
        gf.Contact((-A_HALF, 0, 0), (1, 0, 0), MU, tangent=(0, 1, 0)),
    ]
    grasp = gf.Grasp(contacts)
    J = np.zeros((6, 4))
    for i, axis in enumerate((1.0, -1.0)):  # the left finger is the mirror image
        for j, depth in enumerate((L1, L2)):
            lever = np.array([0.0, depth, 0.0])  # contact minus joint [m]
            J[3 * i : 3 * i + 3, 2 * i + j] = grasp.frames[i].T @ np.cross([0, 0, axis], lever)
    A = np.zeros((4, 2))
    A[0:2, 0] = A[2:4, 1] = (R1, R2)
    act = gf.Actuation(A, [0.0, 0.0], [u_max, u_max], offset=[0.0, SPRING, 0.0, SPRING])
    return gf.ForceProblem(grasp, jacobian=J, actuation=act)


def main() -> None:
    grip = R1 * SPRING / (R1 * L2 - R2 * L1)
    print(f"hand computation: grip n* = {grip:.4f} N, tendon u* = {L1 * grip / R1:.3f} N")
    problem = gripper()
    for W in (0.0, 0.5, 1.0):
        sol = gf.solve(problem, [0, -W, 0, 0, 0, 0])
        print(
            f"load {W:.1f} N: {sol.status}, normal forces {np.round(sol.normal_forces, 4)} N, "
            f"tendons {np.round(sol.actuator_forces, 3)} N, certificate holds: "
            f"{sol.certificate.holds}"
        )
    cap = gf.analysis.capacity(problem, (0, -1, 0))
    print(f"capacity along -y: {cap.scale:.4f} N (2 mu n* = {2 * MU * grip:.4f} N)")
    far = gf.solve(problem, [0, -1.2 * cap.scale, 0, 0, 0, 0])
    print(f"a load 20 % beyond it: {far.status}, ray holds: {far.certificate.holds}")
    weak = gf.solve(gripper(u_max=10.0), np.zeros(6))
    cert = weak.certificate
    print(
        f"tendons limited to 10 N: {weak.status} for every load (the spring alone needs "
        f"{L1 * grip / R1:.2f} N); tendon multipliers in the ray "
        f"{np.round(cert.actuator_upper_multipliers, 3)}"
    )


if __name__ == "__main__":
    main()
