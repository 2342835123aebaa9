#!/usr/bin/env python3
"""A TCP proxy on loopback that cuts connections mid-stream, for the link's fault tests.

Each accepted connection is forwarded to TARGET_PORT; with probability CUT it is cut (both
sides closed at once) after a random number of upstream bytes, which lands inside a frame.
The proxy writes its port to PORT_FILE, the number of connections it cut so far to
PORT_FILE.cuts, and stops by itself after LIFETIME seconds.

usage: cutting_proxy.py PORT_FILE TARGET_PORT CUT LIFETIME SEED
"""
import random
import selectors
import socket
import sys
import time


def main():
    port_file, target, cut, lifetime, seed = sys.argv[1:6]
    target, cut, lifetime = int(target), float(cut), float(lifetime)
    rng = random.Random(int(seed))
    listener = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    listener.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    listener.bind(("127.0.0.1", 0))
    listener.listen(16)
    listener.setblocking(False)
    with open(port_file, "w") as f:
        f.write(f"{listener.getsockname()[1]}\n")
    sel = selectors.DefaultSelector()
    sel.register(listener, selectors.EVENT_READ, None)
    pairs = {}  # socket -> [peer, budget of upstream bytes or None]
    cuts = 0
    end = time.monotonic() + lifetime

    def close_pair(s):
        peer = pairs.pop(s, [None])[0]
        for x in (s, peer):
            if x is not None:
                pairs.pop(x, None)
                try:
                    sel.unregister(x)
                except (KeyError, ValueError):
                    pass
                x.close()

    while time.monotonic() < end:
        for key, _ in sel.select(timeout=0.2):
            s = key.fileobj
            if s is listener:
                try:
                    client, _ = listener.accept()
                except BlockingIOError:
                    continue
                try:
                    upstream = socket.create_connection(("127.0.0.1", target), timeout=2)
                except OSError:
                    client.close()
                    continue
                budget = rng.randint(2000, 3_000_000) if rng.random() < cut else None
                pairs[client] = [upstream, budget]
                pairs[upstream] = [client, None]
                for x in (client, upstream):
                    x.setblocking(False)
                    sel.register(x, selectors.EVENT_READ, None)
                continue
            if s not in pairs:
                continue
            try:
                data = s.recv(65536)
            except OSError:
                data = b""
            if not data:
                close_pair(s)
                continue
            entry = pairs[s]
            peer, budget = entry
            if budget is not None:
                if len(data) >= budget:
                    try:
                        peer.setblocking(True)
                        peer.sendall(data[:budget])
                    except OSError:
                        pass
                    cuts += 1
                    with open(port_file + ".cuts", "w") as f:
                        f.write(f"{cuts}\n")
                    close_pair(s)
                    continue
                entry[1] = budget - len(data)
            try:
                peer.setblocking(True)
                peer.sendall(data)
                peer.setblocking(False)
            except OSError:
                close_pair(s)


if __name__ == "__main__":
    main()
