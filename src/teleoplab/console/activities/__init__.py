"""The console's activities: what a real person does in the browser (docs/console-protocol.md).

``free`` (teleoperate under any mapping), ``calibration`` (3.3.1, by mimicry, keep or redo),
``targeting`` (3.3.2 with the surveys of 3.3.3/3.3.5 and a results page) and ``gripper``
(aperture in, haptic renderer out). Each runs on :func:`teleoplab.runtime.run_session` through
the runner, one session log per run.
"""
