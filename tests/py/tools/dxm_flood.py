"""dxm_flood: sends datagrams to an LCM udpm group (loopback, ttl 0) at a rate paced by count:
before each send it waits (1-ms sleeps) until the wall clock says that many are due, so a slow
machine sends late, never fewer. LCM's short-message framing (magic LC02, sequence number,
channel, NUL, payload) written here, so the sender needs no LCM and nothing but the socket.

dxm_flood.py PORT CHANNEL RATE_PER_S SECONDS LEGIT_DIR BAD_FILE...
sends RATE_PER_S * SECONDS bad payloads (BAD_FILE's bytes, in turn) with the payloads of
LEGIT_DIR's files (sorted by name) spread evenly among them, the first after half a gap, and
prints one JSON line: how many of each file it sent and the seconds it took."""
import json
import os
import socket
import struct
import sys
import time


def main():
    port, channel, rate, seconds, legit_dir = int(sys.argv[1]), sys.argv[2], float(sys.argv[3]), float(sys.argv[4]), \
        sys.argv[5]
    bad_files = sys.argv[6:]
    bad = [open(f, "rb").read() for f in bad_files]
    legit_files = sorted(os.listdir(legit_dir))
    legit = [open(os.path.join(legit_dir, f), "rb").read() for f in legit_files]
    n_bad = int(rate * seconds)
    gap = n_bad // max(len(legit), 1)
    at = {gap // 2 + k * gap: k for k in range(len(legit))}
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_TTL, 0)
    addr, head = ("239.255.76.67", port), channel.encode() + b"\0"
    sent_bad, sent_legit, seqno = [0] * len(bad), 0, 0
    t0 = time.monotonic()
    for i in range(n_bad):
        while i > rate * (time.monotonic() - t0):
            time.sleep(0.001)
        if i in at:
            sock.sendto(b"LC02" + struct.pack(">I", seqno) + head + legit[at[i]], addr)
            seqno, sent_legit = seqno + 1, sent_legit + 1
        k = i % len(bad)
        sock.sendto(b"LC02" + struct.pack(">I", seqno & 0xFFFFFFFF) + head + bad[k], addr)
        seqno, sent_bad[k] = seqno + 1, sent_bad[k] + 1
    print(json.dumps({"bad": dict(zip(bad_files, sent_bad)), "legit": sent_legit, "seconds": time.monotonic() - t0}))


if __name__ == "__main__":
    main()
