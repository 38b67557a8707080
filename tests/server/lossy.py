"""A lossy UDP proxy on loopback: between one client and a server, it drops a share of the
datagrams each way and holds back another share for a while, so that they arrive out of
order."""

import heapq
import random
import select
import socket
import threading
import time


class LossyProxy:
    def __init__(self, server, *, loss=0.2, reorder=0.2, delay=0.03, seed=0):
        self.server, self.loss, self.reorder, self.delay = server, loss, reorder, delay
        self.rng = random.Random(seed)
        self.front = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.front.bind(("127.0.0.1", 0))
        self.back = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.back.bind(("127.0.0.1", 0))
        self.address = self.front.getsockname()
        self.client = None
        self.dropped = self.delayed = self.passed = 0
        self._held: list = []  # (due, order, socket, datagram, to)
        self._order = 0
        self._running = True
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _route(self, sock, datagram, to):
        r = self.rng.random()
        if r < self.loss:
            self.dropped += 1
        elif r < self.loss + self.reorder:
            self.delayed += 1
            self._order += 1
            due = time.monotonic() + self.rng.uniform(0, self.delay)
            heapq.heappush(self._held, (due, self._order, sock, datagram, to))
        else:
            self.passed += 1
            sock.sendto(datagram, to)

    def _run(self):
        while self._running:
            wait = 0.005 if not self._held else max(0.0, self._held[0][0] - time.monotonic())
            ready, _, _ = select.select([self.front, self.back], [], [], min(wait, 0.005))
            for sock in ready:
                datagram, sender = sock.recvfrom(65535)
                if sock is self.front:
                    self.client = sender
                    self._route(self.back, datagram, self.server)
                elif self.client is not None:
                    self._route(self.front, datagram, self.client)
            while self._held and self._held[0][0] <= time.monotonic():
                _, _, sock, datagram, to = heapq.heappop(self._held)
                sock.sendto(datagram, to)

    def close(self):
        self._running = False
        self._thread.join()
        self.front.close()
        self.back.close()
