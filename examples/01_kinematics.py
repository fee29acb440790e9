"""01: the paper's crane: forward and inverse kinematics of poses A and B, the Jacobian.

Run: python examples/01_kinematics.py
"""

import numpy as np

from antiswing import ik, jacobian, paper_crane, tcp_position

crane = paper_crane()
q_a = np.radians([-50.0, 60.0, -60.0])
r_a = tcp_position(crane, q_a)
print("r_A =", np.round(r_a, 4), "m  (paper: -1.038, -1.237, 1.66)")

r_b = r_a + np.array([-3.0, 6.0, 0.0]) / np.sqrt(5.0)
q_b = ik(crane, r_b, q_near=q_a)
print("q_B =", np.round(np.degrees(q_b), 3), "deg  (paper: 31.3, -8.62, -5.64)")
dets = [float(abs(np.linalg.det(jacobian(crane, q)))) for q in (q_a, q_b)]
print(f"|det J| at A and B: {dets[0]:.3f}, {dets[1]:.3f} m^3")
assert np.allclose(tcp_position(crane, q_b), r_b, atol=1e-9)
