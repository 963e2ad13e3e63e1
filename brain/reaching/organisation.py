"""Behavioural organisation (paper Sec. III-D, Fig. 4; Richter, Sandamirskaya & Schoener 2012), as engine nodes.

Each elementary behaviour is an intention node (on while the behaviour is pursued) and a condition-of-satisfaction
(CoS) node (on when it is done). All are nodes of Eq. (1) with h = -5 and tau = 0.1 s (the preconditions and
``fixated`` 0.03 s, below); intentions excite themselves with 1, CoS nodes with 5 (once satisfied, a CoS holds as
long as its task is on), except the joint CoS ``cos_reach`` and the learning window's ``learn_window`` and
``learn_done``, which follow their inputs. Couplings: task -> intention +6,
task -> CoS +1, intention -> CoS +3, CoS -> intention -6, sensor signal -> CoS +3.

The two networks of Fig. 4 share the elementary behaviours "move head" (look) and "move hand" and differ in the
precondition node (a node on with its task, off once the prerequisite's CoS is on, inhibiting the dependent
intention):

- Reach (4a): task ``reach``; precondition ``head_first`` inhibits ``move_hand`` until ``cos_move_head``;
  ``cos_reach`` (the joint CoS, needing both CoS nodes) inhibits ``reach``.
- Learn (4b, "look and learn"): task ``learn``; precondition ``hand_first`` inhibits ``move_head`` until
  ``cos_move_hand``; ``learn_window`` (learn and cos_move_head: the robot looks at its hand) is c_learn of Eq. (2);
  ``learn_done`` (learning window and "learning saturated") drives ``cos_learn``, which inhibits ``learn``.

Sensor inputs (written between steps): ``org.fovea`` (the cued colour in the fovea, 0..1; with the looking system's
end-of-fixation node ``eof`` or its burst generator's ``sbg_done`` it makes ``fixated``, the CoS signal of "move
head": the gaze shift is over and landed on the cue), ``org.hand_at_target`` (from the arm),
``org.learn_saturated`` (Eq. (2) has converged), and the tasks ``org.reach_task``, ``org.learn_task``.

The top-level CoS nodes (``cos_reach``, ``cos_learn``) get no input from the external task, only from their
intention: when the intention has been inhibited, they lose support and decay, and the task starts the next act.
"""

from __future__ import annotations

from dataclasses import dataclass

from brain.dnf import Architecture, ExternalInput, Node

INTENTIONS = ("reach", "learn", "move_head", "move_hand")
COS = ("cos_move_head", "cos_move_hand", "cos_reach", "learn_window", "learn_done", "cos_learn")
PRECONDITIONS = ("head_first", "hand_first")
SIGNALS = ("fixated",)
NODES = INTENTIONS + COS + PRECONDITIONS + SIGNALS


def name(node: str) -> str:
    return f"org.{node}"


@dataclass(frozen=True)
class OrganisationParams:
    h: float = -5.0
    tau: float = 0.1
    intention_self: float = 1.0
    cos_self: float = 5.0
    task_intention: float = 6.0
    task_cos: float = 1.0
    intention_cos: float = 3.0
    cos_intention: float = -6.0
    signal_cos: float = 3.0
    precondition: float = -6.0
    precondition_tau: float = 0.03


def add_organisation(arch: Architecture, p: OrganisationParams | None = None) -> None:
    """Add the nodes and couplings of Fig. 4a and 4b (needs the looking system's ``eof`` node)."""
    p = p or OrganisationParams()
    n = name
    for task in ("reach_task", "learn_task", "fovea", "hand_at_target", "learn_saturated"):
        arch.add(ExternalInput(n(task)))

    def intention(node: str) -> None:
        arch.add(Node(n(node), tau=p.tau, h=p.h, self_excitation=p.intention_self))

    def cos(node: str, self_excitation: float = p.cos_self) -> None:
        arch.add(Node(n(node), tau=p.tau, h=p.h, self_excitation=self_excitation))

    # -- tasks --------------------------------------------------------------------------------------------------
    for task, done in (("reach", "cos_reach"), ("learn", "cos_learn")):
        intention(task)
        arch.connect(n(f"{task}_task"), n(task), p.task_intention)
        arch.connect(n(done), n(task), p.cos_intention)

    # -- shared elementary behaviours: move head (look), move hand ----------------------------------------------
    # The gaze shift is over (the burst generator's "saccade done", held until the end of fixation, or the eof pulse
    # itself) AND the cued colour is in the fovea. Faster than the other nodes: eof is a short pulse.
    arch.add(Node(n("fixated"), tau=0.03, h=p.h))
    arch.connect("sbg_done", n("fixated"), 3.0)
    arch.connect("eof", n("fixated"), 3.0)
    arch.connect(n("fovea"), n("fixated"), 3.0)
    for eb, signal in (("move_head", "fixated"), ("move_hand", "hand_at_target")):
        intention(eb)
        cos(f"cos_{eb}")
        for task in ("reach", "learn"):
            arch.connect(n(task), n(eb), p.task_intention)
            arch.connect(n(task), n(f"cos_{eb}"), p.task_cos)
        arch.connect(n(eb), n(f"cos_{eb}"), p.intention_cos)
        arch.connect(n(f"cos_{eb}"), n(eb), p.cos_intention)
        arch.connect(n(signal), n(f"cos_{eb}"), p.signal_cos)

    # -- preconditions: the one node in which the two networks differ ------------------------------------------
    for pre, task, first, second in (
        ("head_first", "reach", "move_head", "move_hand"),
        ("hand_first", "learn", "move_hand", "move_head"),
    ):
        # Faster than the intentions: the task switches both on at once, and the precondition must win that race.
        arch.add(Node(n(pre), tau=p.precondition_tau, h=p.h))
        arch.connect(n(task), n(pre), p.task_intention)
        arch.connect(n(f"cos_{first}"), n(pre), p.cos_intention)
        arch.connect(n(pre), n(second), p.precondition)

    # -- reach: joint CoS ------------------------------------------------------------------------------------------
    cos("cos_reach", self_excitation=0.0)
    arch.connect(n("cos_move_head"), n("cos_reach"), p.intention_cos)
    arch.connect(n("cos_move_hand"), n("cos_reach"), p.intention_cos)

    # -- learn: learning window, saturation, CoS -------------------------------------------------------------------
    cos("learn_window", self_excitation=0.0)
    arch.connect(n("learn"), n("learn_window"), p.intention_cos)
    arch.connect(n("cos_move_head"), n("learn_window"), p.intention_cos)
    cos("learn_done", self_excitation=0.0)
    arch.connect(n("learn_window"), n("learn_done"), p.intention_cos)
    arch.connect(n("learn_saturated"), n("learn_done"), p.signal_cos)
    cos("cos_learn")
    arch.connect(n("learn"), n("cos_learn"), p.intention_cos)
    arch.connect(n("learn_done"), n("cos_learn"), p.signal_cos)
