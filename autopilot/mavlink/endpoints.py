"""Opening a MAVLink endpoint from its URL: `kind:host:port` (transport.py) with an optional
query string of link faults (linkfault.py). Kept apart so that neither of those imports the
other."""

from __future__ import annotations

from autopilot.mavlink.linkfault import ImpairedTransport, parse_faults
from autopilot.mavlink.transport import TcpIn, TcpOut, Transport, TransportError, UdpIn, UdpOut, parse_endpoint


def open_transport(url: str, instance: int = 0) -> Transport:
    """Open `kind:host:port[?faults]`; faults (loss, dup, reorder, delay_ms, seed...) wrap the
    transport in linkfault.ImpairedTransport."""
    base, _, query = url.partition("?")
    ep = parse_endpoint(base, instance)
    faults = None
    if query:
        faults = parse_faults(query)
        if ep.kind in ("tcpin", "tcp"):
            raise TransportError(
                f"{url!r}: link faults apply to udpin/udpout endpoints only "
                "(a TCP stream cannot lose or reorder packets)"
            )
    try:
        t = {"udpout": UdpOut, "udpin": UdpIn, "tcpin": TcpIn, "tcp": TcpOut}[ep.kind](ep)
    except TransportError:
        raise
    except OSError as exc:
        raise TransportError(f"{ep}: {exc.strerror or exc}") from None
    if faults is not None and faults.active:
        return ImpairedTransport(t, faults)
    return t
