"""A controller of your own for ``auvtrack compare``: a PD law on the pose error in the body frame.

Run it against the built-ins from this folder (the module must be importable):

    auvtrack compare 1+ 2+ pid my_pd:BodyPD --out cmp
    auvtrack compare 1+ my_pd:BodyPD,kp=80,kd=120 --suite standard --runs 4 --out cmp

It is deliberately simple (no model, no integral action): a reference point for your own.
"""

import numpy as np
from auvtrack.controllers import Controller


class BodyPD(Controller):
    """u = [kp R^T (p_d - p) + kd (R^T R_d v_d - v); kp_w e_R + kd_w (w_d - w)], with the attitude
    error e_R = vee(R^T R_d - R_d^T R) / 2 (body frame, zero at R = R_d).

    Parameters
    ----------
    kp, kd : float
        Position (N/m) and linear-velocity (N s/m) gains.
    kp_w, kd_w : float
        Attitude (N m/rad) and angular-velocity (N m s/rad) gains.
    """

    def __init__(self, kp=60.0, kd=100.0, kp_w=40.0, kd_w=30.0):
        self.kp, self.kd, self.kp_w, self.kd_w = kp, kd, kp_w, kd_w

    def step(self, t, state, reference, dt):
        """The body-frame wrench (6,) at time t."""
        R = np.asarray(state.R)
        V = np.asarray(state.V)
        R_d = np.asarray(reference.R)
        E = R.T @ R_d - R_d.T @ R
        e_R = 0.5 * np.array([E[2, 1], E[0, 2], E[1, 0]])
        v_d = R.T @ R_d @ np.asarray(reference.v)
        u = np.empty(6)
        u[:3] = self.kp * (R.T @ (np.asarray(reference.p) - np.asarray(state.p)))
        u[:3] += self.kd * (v_d - V[:3])
        u[3:] = self.kp_w * e_R + self.kd_w * (np.asarray(reference.w) - V[3:])
        return u
