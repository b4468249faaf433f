"""A state topic published from a 1 kHz loop: serialised and written in the loop's own thread,
never blocking it.

rospy offers two publishers, and both cost a 1 kHz loop its rate. The queued one
(``queue_size=N``) hands every message to a thread of its subscriber's connection and then
calls ``time.sleep(0)`` to give that thread the GIL (``rospy.impl.tcpros_pubsub.
QueuedConnection.write_data``): measured in the PR2 twin, 0.23 ms a message on average at load
~5 on two cores, three messages a tick, so the twin ticked at 774 Hz (docs/benchmarks.md,
"The twin at 1 kHz"). The synchronous one (``queue_size=None``) writes in the caller's thread,
but ``sendall`` blocks once a subscriber that stopped reading (a session compiling its kernels)
has filled its socket buffer.

:class:`LoopPublisher` is rospy's synchronous publisher, with rospy's own framing
(``rospy.msg.serialize_message``: length, ``header.seq``, genpy's ``serialize`` into one reused
buffer) and rospy's connections (``TCPROSTransport.write_data``), and one difference: a
subscriber whose socket cannot take a message now (``select`` says not writable) misses that
message (counted in :attr:`LoopPublisher.missed`) instead of stopping the loop, as a queued
publisher's full queue loses its oldest. Linux reports a TCP socket writable while a third of
its send buffer is free (at least 5 KB: 16 KB to start, ``net.ipv4.tcp_wmem``), so a message
smaller than that (the twin's are under 0.5 KB) never waits. Subscribers connect and leave
through rospy as with any publisher; a message goes to the subscribers connected when it is
published.
"""

from __future__ import annotations

import io
import select
import warnings
from typing import Any


class LoopPublisher:
    """``topic`` of message class ``cls``, Nagle off; :meth:`publish` from one loop thread."""

    def __init__(self, topic: str, cls: Any) -> None:
        import rospy

        with warnings.catch_warnings():  # rospy warns that queue_size=None is synchronous
            warnings.simplefilter("ignore", SyntaxWarning)
            self._pub = rospy.Publisher(topic, cls, queue_size=None, tcp_nodelay=True)
        self._buff = io.BytesIO()
        self.missed = 0  # messages a subscriber's full socket could not take

    @property
    def name(self) -> str:
        return str(self._pub.resolved_name)

    def get_num_connections(self) -> int:
        return int(self._pub.get_num_connections())

    def publish(self, msg: Any) -> int:
        """Send ``msg`` to every subscriber that can take it now; how many took it."""
        from rospy.exceptions import TransportException
        from rospy.msg import serialize_message

        impl = self._pub.impl
        if impl is None or impl.closed:
            return 0
        conns = impl.connections  # rospy replaces the list on a change: this one stays whole
        if not conns:
            return 0
        sent, buff = 0, self._buff
        with impl.publock:  # rospy's own publish order and its latch's
            impl.seq += 1
            serialize_message(buff, impl.seq, msg)
            data = buff.getvalue()
            buff.seek(0)
            buff.truncate(0)
            conns = [c for c in conns if c.socket is not None and not c.done]
            try:
                _, ready, _ = select.select((), [c.socket for c in conns], (), 0.0)
            except (OSError, ValueError):  # a socket closed meanwhile: this message is lost
                self.missed += len(conns)
                return 0
            for c in conns:
                if c.socket not in ready:
                    self.missed += 1
                    continue
                try:
                    c.write_data(data)
                    sent += 1
                except (TransportException, OSError, ValueError):  # closed meanwhile
                    c.close()  # rospy removes a closed connection from the topic
            impl.message_data_sent += len(data)
        return sent

    def unregister(self) -> None:
        self._pub.unregister()


__all__ = ["LoopPublisher"]
