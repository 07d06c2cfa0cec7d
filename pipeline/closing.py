"""The hand's closing controller: close each finger until contact stops it, then squeeze with a grip torque.

This is how the DLR hands close on a real robot (joint impedance control with torque sensing), and
what the grasp benchmarks do in simulation as separate stages (pre-grasp -> grasp -> squeeze): the
planned contact configuration is where a finger is expected to touch, but the object is never
exactly where the plan says, so a finger that only goes to its planned joint values either pushes
the object away or closes on air. Here each finger follows a path in joint space, first to its
planned contact configuration and then on along its flexion direction (the hand description's
`closing` section), at the closing speed; it stops where its drive senses contact (the torque
along the path exceeds the touch torque, as a joint-torque sensor would tell) and then, as a stage
of its own, squeezes: its set-point moves grip_torque / kp beyond where it stopped, so the in-plant
PD drive presses with that torque. Fingers that do not close keep their planned pose.

The controller sees only what the robot's own sensors give it: the hand's joint positions and its
commanded set-points; never the object.
"""

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from pipeline.trajectory import ClosingPlan

# Seconds over which a finger's closing speed ramps up from rest.
RAMP_S = 0.1


class HandCloser(LeafSystem):
    """Desired state [q_d; v_d] (2 n_actuated, in the plant's actuator order) of the hand's drives.

    Before t_close it follows `approach` (a trajectory of the actuated joints in the hand
    description's order); after, the closing plan. Input: the plant's full state. The per-finger
    progress along its path, whether contact stopped it, and the set-point are discrete state,
    updated every `period` seconds.
    """

    def __init__(self, plant, hand_model, hand, approach, plan: ClosingPlan, period: float = 0.002):
        super().__init__()
        self._hand = hand
        self._plan = plan
        self._approach = approach
        self._t_end_approach = float(approach.end_time())
        n = hand.n_actuated
        self._n = n
        joints = [plant.GetJointByName(name, hand_model) for name in hand.actuated_joints]
        self._iq = np.array([j.position_start() for j in joints])
        self._lower = np.array([j.position_lower_limits()[0] for j in joints])
        self._upper = np.array([j.position_upper_limits()[0] for j in joints])
        order = [plant.get_joint_actuator(a).joint().name() for a in plant.GetJointActuatorIndices(hand_model)]
        self._perm = np.array([hand.actuated_joints.index(name) for name in order])
        self._kp = float(hand.gains.kp)
        closing = hand.closing
        self._speed = float(plan.speed if plan.speed is not None else closing.speed)
        self._touch = float(closing.touch_torque)
        # Paths: the fingers' joints, their first segment (q_start -> q_contact) and, for the closing
        # fingers, the flexion direction beyond.
        q0 = np.asarray(plan.q_start, float)
        q1 = q0 if plan.q_contact is None else np.asarray(plan.q_contact, float)
        self._q0, self._q1 = q0, q1
        self._fingers = []
        for f in hand.fingers:
            idx = hand.finger_joints(f.name)
            if not idx:
                continue
            closes = f.name in plan.fingers
            d = hand.flexion_vector(f.name)[idx] if closes else np.zeros(len(idx))
            grip = hand.closing.fingers[f.name].grip_torque if closes else 0.0
            seg = float(np.linalg.norm(q1[idx] - q0[idx]))
            travel = seg + (closing.max_travel if closes else 0.0)
            self._fingers.append((np.asarray(idx), d, grip, seg, travel))
        nf = len(self._fingers)
        self._state_input = self.DeclareVectorInputPort("plant_state", plant.num_multibody_states())
        # Discrete state: progress (nf), stopped flags (nf), set-point q_d (n), v_d (n), and where each
        # stopped finger holds (n).
        x0 = np.concatenate([np.zeros(2 * nf), q0, np.zeros(n), q0])
        self._nf = nf
        self._x = self.DeclareDiscreteState(x0)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)
        self._period = period
        self.DeclareVectorOutputPort("desired_state", BasicVector(2 * n), self._output)

    def _point(self, k: int, s: float) -> np.ndarray:
        """The set-point of finger k's joints at progress s (rad of path)."""
        idx, d, _, seg, _ = self._fingers[k]
        if s <= seg or seg == 0.0 and not d.any():
            a = 0.0 if seg == 0.0 else min(s / seg, 1.0)
            return self._q0[idx] + a * (self._q1[idx] - self._q0[idx])
        return np.clip(self._q1[idx] + (s - seg) * d, self._lower[idx], self._upper[idx])

    def _tangent(self, k: int, s: float) -> np.ndarray:
        idx, d, _, seg, _ = self._fingers[k]
        if s < seg:
            return (self._q1[idx] - self._q0[idx]) / seg
        return d

    def _update(self, context, discrete_state):
        t = context.get_time()
        plan = self._plan
        if t < plan.t_close:
            return
        x = context.get_discrete_state(self._x).get_value().copy()
        nf, n = self._nf, self._n
        progress, stopped = x[:nf], x[nf : 2 * nf]
        q_d, v_d, q_hold = x[2 * nf : 2 * nf + n], x[2 * nf + n : 2 * nf + 2 * n], x[2 * nf + 2 * n :]
        state = self._state_input.Eval(context)
        q = state[self._iq]
        v_d[:] = 0.0
        if t < plan.t_squeeze:
            for k, (idx, _, _, _, travel) in enumerate(self._fingers):
                if stopped[k]:
                    continue
                if progress[k] >= travel:
                    q_hold[idx] = q_d[idx] = self._point(k, progress[k])
                    continue
                u = self._tangent(k, progress[k])
                # The drive's torque along the path: what the finger's torque sensing reads.
                tau = self._kp * float((q_d[idx] - q[idx]) @ u) if t > plan.t_close else 0.0
                if tau > self._touch:
                    # Contact: the finger holds where it is, pressing no further until the squeeze,
                    # so that the first finger to arrive does not push the object away from the others.
                    stopped[k] = 1.0
                    q_hold[idx] = q_d[idx] = q[idx]
                    continue
                # The speed ramps up over the first RAMP_S so that the finger's own inertia does not
                # read as contact.
                speed = self._speed * min(1.0, (t - plan.t_close) / RAMP_S)
                progress[k] = min(progress[k] + speed * self._period, travel)
                q_hold[idx] = q_d[idx] = self._point(k, progress[k])
                v_d[idx] = speed * u
        elif t <= plan.t_squeezed + self._period:
            ramp = min(1.0, (t - plan.t_squeeze) / max(plan.t_squeezed - plan.t_squeeze, 1e-9))
            for idx, d, grip, _, _ in self._fingers:
                q_d[idx] = q_hold[idx] + ramp * (grip / self._kp) * d
        else:
            return
        discrete_state.get_mutable_vector(self._x).set_value(x)

    def _output(self, context, output):
        t = context.get_time()
        n = self._n
        if t < self._plan.t_close:
            ta = min(t, self._t_end_approach)
            q_d = self._approach.value(ta)[:, 0]
            v_d = self._approach.EvalDerivative(ta, 1)[:, 0] if t < self._t_end_approach else np.zeros(n)
        else:
            x = context.get_discrete_state(self._x).get_value()
            q_d, v_d = x[2 * self._nf : 2 * self._nf + n], x[2 * self._nf + n : 2 * self._nf + 2 * n]
        output.SetFromVector(np.concatenate([q_d[self._perm], v_d[self._perm]]))

    def stopped_fingers(self, context) -> list[str]:
        """The closing fingers that contact stopped, by name."""
        x = context.get_discrete_state(self._x).get_value()
        names = [f.name for f in self._hand.fingers if self._hand.finger_joints(f.name)]
        return [name for k, name in enumerate(names) if x[self._nf + k] > 0.5 and name in self._plan.fingers]
