"""A slow TCP reader: send() may take only part of a frame. The stream writer keeps the rest
and sends it first, so the reader always sees whole frames; when its backlog is full, new
frames are dropped whole."""

from __future__ import annotations

import socket

from pymavlink.dialects.v20 import ardupilotmega as m

from autopilot.mavlink import transport as tr


def _frames(n: int) -> list[bytes]:
    mav = m.MAVLink(None, 1, 1)
    return [bytes(m.MAVLink_statustext_message(6, f"frame {i:05d}".encode() * 3).pack(mav)) for i in range(n)]


def test_a_full_socket_buffer_never_cuts_a_frame(monkeypatch):
    monkeypatch.setattr(tr, "MAX_BACKLOG_BYTES", 64 * 1024)
    a, b = socket.socketpair()
    a.setsockopt(socket.SOL_SOCKET, socket.SO_SNDBUF, 4096)
    b.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
    a.setblocking(False)
    w = tr._StreamWriter()
    frames = _frames(3000)
    for f in frames:  # the reader reads nothing meanwhile
        w.write(a, f)
    assert w.backlog.get(a), "the socket never filled: the test proves nothing"
    assert w.dropped > 0
    b.setblocking(False)
    got = bytearray()
    for _ in range(10000):
        w.flush(a)
        try:
            got += b.recv(65536)
        except BlockingIOError:
            if not w.backlog.get(a):
                break
    parser = m.MAVLink(None)
    msgs = parser.parse_buffer(bytes(got)) or []
    assert all(x.get_type() == "STATUSTEXT" for x in msgs)
    assert len(msgs) == len(frames) - w.dropped
    texts = [x.text for x in msgs]
    assert texts == sorted(texts)  # in order, none cut or duplicated
    a.close()
    b.close()
