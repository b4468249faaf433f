"""The operator console: a real person in a browser as the operator (docs/console-protocol.md).

``teleoplab console`` serves a page that sends pointer samples and draws the state the server
sends; the server (:mod:`.server`, :mod:`.hub`) runs the same runtime, mapping, safety
supervisor and session log as ``teleoplab run``, one :mod:`activity <.activities.base>` at a
time (:mod:`.runner`), with the pointer as the hand tracker (:mod:`.pointer`).
"""
