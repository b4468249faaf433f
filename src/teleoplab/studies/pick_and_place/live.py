"""Pick-and-place trials (§5.3) on the real-time runtime, logged for the study's own analysis.

The task's world runs on the one chain — the runtime's clock, safety supervisor, haptic chain
and session log: a session of its own through :func:`teleoplab.runtime.session.run_session`
(:func:`run_pick_and_place_session`, simulated or in real time against hardware backends), and
each block of the simulated chapter 5 study (:func:`run_block`, called by
:mod:`teleoplab.studies.pick_and_place.protocol`) on the virtual clock, with the same objects
(:func:`session_config`, :func:`chain_devices`). Both logs are scored by the same code:
:func:`teleoplab.studies.pick_and_place.metrics.trial_table`.

The pieces, wired through the backend registry:

* robot ``cartesian`` (:mod:`teleoplab.runtime.backends.sim_cartesian`): the scene's hand on
  its Cartesian servos; gripper and haptic device ``sim`` on the same scene (one grasp station
  built around the protocol's :class:`~teleoplab.studies.pick_and_place.world.PickPlaceWorld`);
* tracker ``grasping`` (:class:`GraspingTracker`, registered here): the simulated person of
  :mod:`teleoplab.operator.grasping`, who decides every 10 ms from what they perceive (the
  same stimuli as in the study) and reports the hand position they command — the hand tracker
  of a person who moves the robot's hand directly (mapping: the identity in the table frame);
  their intended pinch drives the device worn on their fingers;
* the study's :class:`~teleoplab.haptics.HapticRenderer` (its grip controller) as the runtime's
  renderer, and the study's experimenter (:class:`EventTally`) watching the scene every 10 ms.

The log has the runtime's streams plus the study's ``gripper`` (100 Hz) and ``platform``
(1 kHz) streams and its ``block_start``/``trial_start``/counted/``trial_end``/``survey``
events. The task's per-trial helpers are those of :mod:`.trial`: the stimuli, the gripper
row, the experimenter's resets and the between-trial tidying.

The world's recipe (:func:`world_recipe`: object, world seed, grip controller, finger
impedance, modes) is the log's ``renderer`` metadata, so ``teleoplab replay`` rebuilds the
study's renderer in the state the session started with (:func:`world_from_recipe`) and
reproduces the session's robot, gripper and haptic commands bit for bit.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from contextlib import ExitStack
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from teleoplab.errors import ConfigError, FileFormatError, SimulationError
from teleoplab.haptics import HapticModes
from teleoplab.operator.grasp_traits import GraspTraits, draw_grasp_traits
from teleoplab.operator.grasping import Experience, GraspMemory, PickAndPlaceOperator
from teleoplab.runtime.backend_spec import BackendSpec, Option
from teleoplab.runtime.backends.grasp_station import GraspStation
from teleoplab.runtime.backends.sim_cartesian import TableMapping
from teleoplab.runtime.clock import SimClock
from teleoplab.runtime.devices import HandSample, HandTracker
from teleoplab.runtime.haptic_chain import HapticChain
from teleoplab.runtime.loop import Devices, RunResult, Runtime
from teleoplab.runtime.orientation import yaw_quaternion
from teleoplab.runtime.recorder import RuntimeRecorder
from teleoplab.runtime.registry import BackendContext, register_backend
from teleoplab.runtime.replay import register_replay_renderer
from teleoplab.runtime.safety import SafetyLimits, SafetyState, SafetySupervisor
from teleoplab.runtime.session import SessionConfig, build_devices, run_session
from teleoplab.runtime.view3d import table_view
from teleoplab.sim.scene import PickPlaceScene, target_surface_m
from teleoplab.studies.pick_and_place import trial as trial_steps
from teleoplab.studies.pick_and_place.events import EventTally
from teleoplab.studies.pick_and_place.felt import FeltCoils
from teleoplab.studies.pick_and_place.seen import LocalScene, Look, SceneSeen
from teleoplab.studies.pick_and_place.survey import rate_block
from teleoplab.studies.pick_and_place.trial import (
    TrialRecord,
    TrialSpec,
    session_streams,
    world_view,
)
from teleoplab.studies.pick_and_place.world import PickPlaceWorld

if TYPE_CHECKING:
    from teleoplab.haptics import HapticOutput, HapticRenderer
    from teleoplab.runtime.log_process import SessionLog
    from teleoplab.runtime.session_config import JSONObject

_HAPTICS_SAFE = (SafetyState.STOPPING, SafetyState.STOPPED, SafetyState.ESTOP)
_WRIST_OFFSETS_S = np.arange(3) / 3000.0  # the BMA150's samples within a 1 ms tick
DECISION_TICKS = 10  # the person perceives and decides every 10 ms (as in the study)
PAUSE_S = 0.5  # between trials: the person holds still
ALL_FEEDBACK = HapticModes(grip=True, contact=True, vibration=True)


def _ms(t_s: float) -> int:
    """A session time as whole 1 ms ticks: the protocol's schedule compares ticks, not
    floats, so the rounding of the session time never moves a decision or a trial's end."""
    return round(t_s * 1e3)


@dataclass(frozen=True)
class RuntimeTrials:
    """One block of pick-and-place trials under one haptic condition."""

    object_name: str = "block"  # or "cup" (the study's groups)
    modes: HapticModes = ALL_FEEDBACK
    controller: str = "switching"  # or "scheduling" (§6.2)
    trials: int = 2
    max_trial_s: float = 20.0
    subject: str = "S01"
    seed: int = 0
    block: int = 0  # the block's index in the subject's session (the study runs several)
    label: str = "condition 1"  # what the experimenters see (blinded, §5.3)
    log_wrist: bool = False  # also log the 3 kHz wrist accelerometer (``wrist_accel``)
    robot: str = "slides"  # what carries the gripper: its slides, or the PR2 arm ("pr2-arm")
    link: str = "sim"  # "ros1": the robot, its gripper and its scene over ROS 1 (docs/ros.md)


class GraspingTracker(HandTracker):
    """The simulated grasping person as the hand tracker (see the module docstring).

    Perceives the scene at the tick's time (its ``advance`` steps the shared physics first),
    so the decision at ``t`` sees the world at ``t``, as in the study's loop. Its ``SPEC`` is
    declared below :class:`PickPlaceOnRuntime`, the type of its one option."""

    dims = 3  # the hand in the table frame, the Cartesian arm's

    def __init__(self, context: BackendContext, *, protocol: PickPlaceOnRuntime) -> None:
        super().__init__()
        self.protocol = protocol
        self.station = GraspStation.shared(context)
        self.rate_hz = 1.0 / (DECISION_TICKS * context.period_s)

    def _open(self) -> None:  # after every device is built: the pinch is the person's
        self.station.intended_aperture = lambda t_s: self.protocol.aperture_m

    def advance(self, now_s: float) -> None:
        self.station.advance(now_s)

    @property
    def oriented(self) -> bool:
        """The person turns the hand (the jaws square to the object): samples carry it."""
        return True

    def read(self, now_s: float) -> HandSample | None:
        hand = self.protocol.decide(now_s)
        if hand is None:
            return None
        quat = yaw_quaternion(self.protocol.yaw_rad)  # about the table frame's +z (up)
        return HandSample(now_s, float(hand[0]), float(hand[1]), True, float(hand[2]), quat)


register_backend("tracker", "grasping", GraspingTracker)


def jaw_period_rad(sc: PickPlaceScene) -> float:
    """The turn that shows the jaws the same pair of faces of the scene's object: a quarter
    turn for a square block, half a turn otherwise (the cup's two soft walls)."""
    o = sc.object
    square = sc.wall is None and o.half_width_m == o.half_depth_m
    return 0.5 * math.pi if square else math.pi


RENDERER_BUILDER = "pick_and_place_world"


def world_recipe(spec: RuntimeTrials, traits: GraspTraits, *, world_seed: int) -> dict[str, object]:
    """How the block's world is built and settled: the log's ``renderer`` metadata, from which
    a replay rebuilds the renderer in the state the session started with (its tare window
    and filters settled with the scene, :meth:`PickPlaceWorld.start_block`)."""
    return {
        "builder": RENDERER_BUILDER,
        "module": __name__,
        "object_name": spec.object_name,
        "world_seed": world_seed,
        "grip_controller": spec.controller,
        "finger_stiffness_n_per_m": traits.finger_stiffness_n_per_m,
        "finger_damping_ns_per_m": traits.finger_damping_ns_per_m,
        "modes": asdict(spec.modes),
        "object_at": "white",
        "robot": spec.robot,
    }


def world_from_recipe(recipe: JSONObject) -> PickPlaceWorld:
    """The world of :func:`world_recipe`, built and settled for its block (deterministic:
    the same recipe gives the same scene, sensors and renderer state)."""
    try:
        world = PickPlaceWorld(
            recipe["object_name"],
            seed=int(recipe["world_seed"]),
            grip_controller=recipe["grip_controller"],
            finger_stiffness_n_per_m=float(recipe["finger_stiffness_n_per_m"]),
            finger_damping_ns_per_m=float(recipe["finger_damping_ns_per_m"]),
            robot=str(recipe.get("robot", "slides")),  # (logs before the arm: the slides)
        )
        modes = HapticModes(**recipe["modes"])
        object_at = recipe["object_at"]
    except (KeyError, TypeError) as exc:
        raise FileFormatError(f"bad pick-and-place world recipe ({exc}): {recipe!r}") from None
    world.start_block(modes, object_at)
    return world


def _replay_renderer(recipe: JSONObject) -> HapticRenderer:
    return world_from_recipe(recipe).renderer


register_replay_renderer(RENDERER_BUILDER, _replay_renderer)


class PickPlaceOnRuntime:
    """The trials' state machine: ``decide`` runs in the tracker, ``__call__`` as the
    runtime's ``on_tick`` (the experimenter, the study's streams and events)."""

    def __init__(
        self,
        spec: RuntimeTrials,
        traits: GraspTraits,
        rng: np.random.Generator,
        *,
        start_s: float = 0.0,
        resume_after_problem: bool = False,
        seen: Callable[[PickPlaceWorld], SceneSeen] | None = None,
    ) -> None:
        self.spec, self.traits, self.rng = spec, traits, rng
        self.resume_after_problem = resume_after_problem
        self.recipe = world_recipe(spec, traits, world_seed=int(rng.integers(1 << 30)))
        self.world = world_from_recipe(self.recipe)
        # §4.3.2's finger assignment at the start (the log's, so that a replay renders alike)
        self.recipe["index_is_left"] = self.world.index_is_left()
        #: the robot's scene as the person and the experimenter see it (:mod:`.seen`): the
        #: world's own scene, or ``seen(world)`` (a robot's over ROS, :mod:`.seen_ros1`)
        self.seen: SceneSeen = (
            LocalScene(self.world.scene, self.world) if seen is None else seen(self.world)
        )
        self.memory = GraspMemory()
        self.felt = FeltCoils()
        self.aperture_m = float(self.world.scene.aperture_m())
        # the person's hand starts where the robot's is seen (a remote robot's may not be home)
        self.hand = self.world.scene.hand_pos_m() if seen is None else self.seen.hand_pos_m()
        self.yaw_rad = 0.0  # the hand's heading (table frame): the robot's at the start, 5.2.3
        self.index = 0  # the trial running or next
        self.person: PickAndPlaceOperator | None = None
        self.tally: EventTally | None = None
        self.trial: TrialSpec | None = None
        self.t_start = 0.0
        self.start_s = start_s  # the block's first tick on the session clock
        self.next_start_s = start_s + DECISION_TICKS * 1e-3  # the first tick opens the block
        self.lost_at: float | None = None
        self.experiences: list[Experience] = []
        self.times: list[float] = []
        self.unstable_trials = 0
        self.log: Any = None  # the session's log (SessionLog) from the first tick on
        self.opened = False  # block_start written
        self.restart_s: float | None = None  # set when the world must be set up again
        self.ratings: dict[str, float] = {}  # the presence survey, once the block is done
        self.end_s = start_s  # the block's last tick (the survey's)
        self.done = False
        self._look: Look | None = None  # the scene as seen at decision tick
        self._look_ms = -1  # ... this one (ms)

    # -- the tracker's side -------------------------------------------------------------------
    def decide(self, t_s: float) -> np.ndarray | None:
        """The person's hand command at a decision tick (None between decisions)."""
        if _ms(t_s) % DECISION_TICKS:
            return None
        if self.person is None and not self.done and _ms(t_s) >= _ms(self.next_start_s):
            self._start_trial(t_s)
        if self.person is not None:
            # nothing moves the scene between this and the tick's on_tick (the physics stepped
            # to t_s before): the person and the experimenter see one look
            look = self._look = self.seen.look()
            self._look_ms = _ms(t_s)
            stimuli = trial_steps.person_stimuli(self.world, self.seen, t_s, self.felt, look)
            command = self.person.step(stimuli)
            self.hand, self.aperture_m = command.hand_m, float(command.aperture_m)
            self.yaw_rad = command.yaw_rad
        return self.hand

    def _start_trial(self, t_s: float) -> None:
        i, sc = self.index, self.world.scene
        start, goal = ("white", "blue") if i % 2 == 0 else ("blue", "white")
        self.trial = TrialSpec(i, start, goal, self.spec.modes, self.spec.max_trial_s)
        self.person = PickAndPlaceOperator(
            self.traits,
            self.rng,
            object_width_m=2 * sc.object.half_width_m,
            start_surface_m=target_surface_m(start),
            goal_surface_m=target_surface_m(goal),
            hand_m=self.seen.hand_pos_m(),
            memory=self.memory,
            hand_yaw_rad=self.yaw_rad,
            object_period_rad=jaw_period_rad(sc),
        )
        self.tally = EventTally(goal_xy_m=target_surface_m(goal)[:2], wall=sc.wall)
        self.t_start, self.lost_at = t_s, None
        data = {"block": self.spec.block, "trial": i, "from": start, "to": goal}
        self.log.event(t_s, "trial_start", data)

    # -- the runtime's on_tick ----------------------------------------------------------------
    def __call__(self, runtime: Runtime, t_s: float) -> None:
        log = self.log
        if not self.opened:
            self.opened = True
            self.seen.on_start(runtime.clock)
            _block_start(log, self.spec, t_s)
        self.seen.queue_platform(t_s)  # logged in blocks, at decision ticks (_log_platform)
        if self.spec.log_wrist:  # the tick's three 3 kHz samples
            packet = runtime.gripper_reading.accel_m_s2
            log.write_block("wrist_accel", t_s + _WRIST_OFFSETS_S, packet)
        chain = runtime.haptics
        out = chain.last_output if chain is not None else None
        if out is not None:
            self._feel(runtime, out)
            self.world.out = out
        if _ms(t_s) % DECISION_TICKS:
            return
        self._log_platform()
        if self.person is None:
            return
        assert self.tally is not None and self.trial is not None
        look = self._look if self._look_ms == _ms(t_s) else None
        self.tally.observe(world_view(self.seen, t_s, look))
        problem = _physics_problem(runtime)
        self.lost_at = trial_steps.experimenter_resets(
            self.seen, self.person, self.tally, self.trial, t_s, self.lost_at
        )
        row = trial_steps.gripper_row(self.world, self.seen, t_s, self.person.phase)
        log.write("gripper", t_s, row[1:])
        timed_out = _ms(t_s) - _ms(self.t_start) >= _ms(self.trial.max_time_s)
        if problem is not None or self.person.phase == "done" or timed_out:
            self._end_trial(runtime, t_s, problem)

    def _log_platform(self) -> None:
        """The platform's samples of the ticks since the last call, as one block."""
        t, values = self.seen.platform_block()
        if len(t):
            self.log.write_block("platform", t, values)

    def _feel(self, runtime: Runtime, out: HapticOutput) -> None:
        """What the coils delivered this tick (3 samples at 3 kHz): the rendered samples, or
        the device's safe state (platforms retracted) when the supervisor asked for it."""
        if runtime.safety.state in _HAPTICS_SAFE:
            sent = runtime.devices.haptic.last_command  # type: ignore[union-attr]
            index, thumb = np.full((1, 3), sent.index_n), np.full((1, 3), sent.thumb_n)
        else:
            index, thumb = out.coil_index_samples_n, out.coil_thumb_samples_n
        self.felt.add(index.reshape(1, 3), thumb.reshape(1, 3))

    def _end_trial(self, runtime: Runtime, t_s: float, problem: str | None) -> None:
        assert self.person is not None and self.tally is not None and self.trial is not None
        tally, spec, log = self.tally, self.trial, self.log
        tally.finish(world_view(self.seen, t_s))
        for t, kind, data in tally.events:
            log.event(t, kind, {"block": self.spec.block, "trial": spec.index, **data})
        if problem is not None:
            self.unstable_trials += 1
            data = {"block": self.spec.block, "trial": spec.index, "reason": problem}
            log.event(t_s, "physics_unstable", data)
        completed = self.person.phase == "done"
        record = TrialRecord(
            spec,
            self.t_start,
            t_s,
            np.empty((0, 0)),
            np.empty((0, 0)),
            None,
            tally.events,
            tally.counts(),
            self.person.experience,
            problem,
            completed=completed,
        )
        trial_steps.tidy_after_trial(self.seen, spec, record)
        log.event(
            t_s,
            "trial_end",
            {
                "block": self.spec.block,
                "trial": spec.index,
                "completed": completed,
                "physics_problem": problem,
                "notes": record.notes,
            },
        )
        self.experiences.append(self.person.experience)
        self.times.append(t_s - self.t_start)
        self.person = self.tally = self.trial = None
        self.index += 1
        self.next_start_s = t_s + PAUSE_S
        if self.index >= self.spec.trials:
            self._finish(runtime, t_s)
        elif problem is not None and self.resume_after_problem:
            # the scene is no longer trustworthy: the caller sets it up again and goes on
            self.restart_s = t_s
            runtime.stop()
        elif problem is not None:
            self._finish(runtime, t_s)

    def resume(self) -> None:
        """After a trial whose physics went unstable (:attr:`restart_s`): the experimenter
        sets the scene up again with the object on that trial's goal (a new world state, its
        tare window settled) and the block goes on :data:`PAUSE_S` later."""
        assert self.restart_s is not None
        goal = "blue" if (self.index - 1) % 2 == 0 else "white"
        self.world.start_block(self.spec.modes, goal)
        self.aperture_m = float(self.world.scene.aperture_m())
        self.hand = self.world.scene.hand_pos_m()
        self.start_s = self.next_start_s = self.restart_s + PAUSE_S
        self.restart_s = None

    def _finish(self, runtime: Runtime, t_s: float) -> None:
        tr = self.traits
        ratings = rate_block(
            self.experiences,
            self.times,
            bias=tr.rating_bias,
            noise_sd=tr.rating_noise,
            rng=self.rng,
        )
        self.ratings, self.end_s = ratings, t_s
        self.log.event(
            t_s,
            "survey",
            {
                "block": self.spec.block,
                "label": self.spec.label,
                **ratings,
                "answered_by": "model",
            },  # a formula's answers, not measured
        )
        self.done = True
        runtime.stop()


def _physics_problem(runtime: Runtime) -> str | None:
    """Why the session's simulated robot scene can no longer be trusted (its physics guard),
    or None; a robot that is not simulated here (over ROS) has no such guard in this process."""
    station = getattr(runtime.devices.robot, "station", None)
    return station.physics_problem if isinstance(station, GraspStation) else None


GraspingTracker.SPEC = BackendSpec(
    "the pick-and-place study's simulated person (chapter 5): decides every 10 ms from what "
    "they perceive and commands the robot's hand, table frame",
    options=(Option("protocol", PickPlaceOnRuntime, None, "the trials' state machine (required)"),),
)


def session_config(
    protocol: PickPlaceOnRuntime,
    *,
    clock: str = "sim",
    rt_priority: int | None = None,
    limits: SafetyLimits | None = None,
    options: dict[str, dict[str, object]] | None = None,
) -> SessionConfig:
    """The chain a block of trials runs on, for a live session and the study alike: the
    ``grasping`` person as tracker, the ``cartesian`` (or ``pr2-arm``) arm, the ``sim``
    gripper and device on the protocol's world, the supervisor's ``limits``, the block's
    feedback modalities. With ``spec.link == "ros1"`` the arm is ``ros1_cartesian`` in the
    table frame and the gripper ``ros1`` (the robot or its twin over ROS 1); the device stays
    the person's, on the world. ``options``: more backend options by kind (``robot``,
    ``gripper``), e.g. ``stale_after_s``."""
    spec, traits = protocol.spec, protocol.traits
    modalities = [
        m for m, on in zip(("grip", "contact", "accel"), _flags(spec.modes), strict=True) if on
    ]
    if spec.link == "ros1":  # the robot's arm and gripper over ROS, on its own clock
        robot, gripper = "ros1_cartesian", "ros1"
        robot_options: dict[str, object] = {"frame": "table"}
        gripper_options: dict[str, object] = {}
    elif spec.link == "sim":
        robot, gripper = ("cartesian" if spec.robot == "slides" else "pr2-arm"), "sim"
        robot_options = {"object_name": spec.object_name, **_ROBOT_OPTIONS[spec.robot]}
        gripper_options = {"object_name": spec.object_name}
    else:
        raise ConfigError(f"the task's link to the robot is sim or ros1, got {spec.link!r}")
    extra = options or {}
    return SessionConfig(
        tracker="grasping",
        robot=robot,
        gripper=gripper,
        options={
            "tracker": {"protocol": protocol},
            "robot": {**robot_options, **extra.get("robot", {})},
            "gripper": {**gripper_options, **extra.get("gripper", {})},
            "haptic": {
                "finger_stiffness_n_per_m": traits.finger_stiffness_n_per_m,
                "finger_damping_ns_per_m": traits.finger_damping_ns_per_m,
            },
        },
        modalities=tuple(modalities),
        clock=clock,
        duration_s=spec.trials * (spec.max_trial_s + PAUSE_S) + 1.0,
        seed=spec.seed,
        limits=limits or SafetyLimits(),
        tracker_rate_hz=100.0,
        rt_priority=rt_priority,
        metadata={**_metadata(spec, traits), "renderer": protocol.recipe},
    )


def chain_devices(config: SessionConfig, protocol: PickPlaceOnRuntime) -> Devices:
    """The session's devices from the registry, sharing one grasp station around the
    protocol's world (its scene time is the session's ``protocol.start_s``)."""
    world = protocol.world
    context = BackendContext(period_s=config.period_s, seed=config.seed)
    GraspStation.around(
        context, world.scene, world.device, world.pressure, world.wrist, start_s=protocol.start_s
    )
    return build_devices(config, context)


def run_pick_and_place_session(
    spec: RuntimeTrials,
    log_path: str | Path,
    *,
    clock: str = "sim",
    rt_priority: int | None = None,
    limits: SafetyLimits | None = None,
    options: dict[str, dict[str, object]] | None = None,
) -> tuple[RunResult, PickPlaceOnRuntime]:
    """Run ``spec.trials`` trials through :func:`run_session` and log them (see the module
    docstring); the subject's traits are drawn from ``spec.seed``. With ``spec.link ==
    "ros1"`` (and ``clock="wall"``) the robot is a PR2 or its twin over ROS 1 and the scene
    is seen over its topics (:class:`~teleoplab.studies.pick_and_place.seen_ros1.TwinScene`);
    ``options["scene"]``: that scene's topic names."""
    rng = np.random.default_rng(spec.seed)
    traits = draw_grasp_traits(rng)
    seen = None
    if spec.link == "ros1":
        from teleoplab.studies.pick_and_place.seen_ros1 import TwinScene

        scene_options = dict((options or {}).get("scene", {}))

        def seen(world: PickPlaceWorld) -> SceneSeen:
            return TwinScene(world, **scene_options)  # type: ignore[arg-type]

    protocol = PickPlaceOnRuntime(spec, traits, rng, seen=seen)
    try:
        return _run_session(spec, protocol, log_path, clock, rt_priority, limits, options)
    finally:
        protocol.seen.close()


def _run_session(
    spec: RuntimeTrials,
    protocol: PickPlaceOnRuntime,
    log_path: str | Path,
    clock: str,
    rt_priority: int | None,
    limits: SafetyLimits | None,
    options: dict[str, dict[str, object]] | None,
) -> tuple[RunResult, PickPlaceOnRuntime]:
    config = session_config(
        protocol, clock=clock, rt_priority=rt_priority, limits=limits, options=options
    )
    devices = chain_devices(config, protocol)

    def on_tick(runtime: Runtime, t_s: float) -> None:
        if protocol.log is None:
            protocol.log = runtime.recorder.log if runtime.recorder is not None else None
        protocol(runtime, t_s)

    result = run_session(
        config,
        log_path,
        mapping=TableMapping(),
        devices=devices,
        on_tick=on_tick,
        renderer=protocol.world.renderer,
        index_is_left=bool(protocol.recipe["index_is_left"]),
        streams=session_streams(log_wrist=spec.log_wrist),
        view=table_view(_servo_box(devices), spec.object_name),
    )
    return result, protocol


#: The robot backend's options besides the object: the arm works in the table frame, the
#: grasping person's.
_ROBOT_OPTIONS: dict[str, dict[str, object]] = {"slides": {}, "pr2-arm": {"frame": "table"}}


def _servo_box(devices: Devices) -> list[list[float]] | None:
    """The Cartesian servos' box (the 3-D view's workspace outline)."""
    doc = devices.robot.controller().to_dict()
    return None if doc is None else doc.get("workspace_m")  # type: ignore[return-value]


def run_block(
    recorder: RuntimeRecorder,
    protocol: PickPlaceOnRuntime,
    *,
    limits: SafetyLimits | None = None,
) -> RunResult:
    """The simulated study's block (§5.3) on the chain a live session runs (the devices of
    :func:`chain_devices`, the supervisor, the haptic chain with the world's renderer, the
    protocol as ``on_tick``), on the virtual clock from ``protocol.start_s`` into the subject's
    log (``recorder``: its runtime streams, shared by the blocks of a session). Ends with the
    block's last trial, or after a trial whose physics went unstable (``protocol.restart_s``
    is then set: the caller sets the world up again and runs the rest)."""
    config = session_config(protocol, limits=limits)
    devices = chain_devices(config, protocol)
    arm = devices.robot.controller()
    protocol.log = recorder.log
    runtime = Runtime(
        devices,
        TableMapping(),
        arm,
        period_s=config.period_s,
        clock=SimClock(),
        safety=SafetySupervisor(config.limits, clamp=arm.clamp, dims=3),
        haptics=HapticChain(
            config.modalities,
            renderer=protocol.world.renderer,
            period_s=config.period_s,
            index_is_left=bool(protocol.recipe["index_is_left"]),  # §4.3.2, the arm's
        ),
        recorder=recorder,
        on_tick=protocol,
    )
    with ExitStack() as connected:
        for device in devices.all():
            connected.enter_context(device)
        result = runtime.run(config.duration_s, start_s=protocol.start_s)
    if not (protocol.done or protocol.restart_s is not None):
        raise SimulationError(
            f"block {protocol.spec.block} did not end within {config.duration_s} s"
        )
    return result


def _flags(modes: HapticModes) -> tuple[bool, bool, bool]:
    return (modes.grip, modes.contact, modes.vibration)


def _block_start(log: SessionLog, spec: RuntimeTrials, t_s: float) -> None:
    modes = asdict(spec.modes)
    data = {"block": spec.block, "label": spec.label, **modes, "controller": spec.controller}
    log.event(t_s, "block_start", data)


def _metadata(spec: RuntimeTrials, traits: GraspTraits) -> dict[str, object]:
    """The study's subject metadata (what the analysis reads), on the runtime."""
    return {
        "protocol": "pick_and_place",
        "runtime": True,
        "subject": spec.subject,
        "group": spec.object_name,
        "object": spec.object_name,
        "robot": spec.robot,
        "study_seed": spec.seed,
        "grasp_traits": asdict(traits),
        "trials_per_block": spec.trials,
        "unblinding": {"condition 1": {**asdict(spec.modes), "controller": spec.controller}},
    }


__all__ = [
    "GraspingTracker",
    "PickPlaceOnRuntime",
    "RuntimeTrials",
    "chain_devices",
    "run_block",
    "run_pick_and_place_session",
    "session_config",
    "world_from_recipe",
    "world_recipe",
]
