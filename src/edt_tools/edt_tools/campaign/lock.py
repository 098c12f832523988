"""One campaign per results folder: an exclusive ``flock`` on ``DIR/.campaign.lock`` for the
campaign's whole life, so a second campaign into the same ``--out`` is refused at once."""

import fcntl
import os
from pathlib import Path

from edt_tools.campaign.store import LOCK, StoreError


class CampaignLock:
    """``with CampaignLock(out):`` holds ``out``'s lock (creating ``out`` if missing); StoreError
    naming the holder's pid if another campaign holds it. A folder it created and that holds
    nothing else when it is released is removed again."""

    def __init__(self, out: Path) -> None:
        self.out = out
        self.created = False
        self.fd = -1

    def __enter__(self) -> "CampaignLock":
        self.created = not self.out.exists()
        self.out.mkdir(parents=True, exist_ok=True)
        path = self.out / LOCK
        self.fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW | os.O_CLOEXEC, 0o644)
        try:
            fcntl.flock(self.fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.pread(self.fd, 32, 0).decode(errors="replace").strip() or "?"
            os.close(self.fd)
            raise StoreError(f"--out: {self.out} is in use by another campaign (pid {holder})") from None
        os.ftruncate(self.fd, 0)
        os.pwrite(self.fd, f"{os.getpid()}\n".encode(), 0)
        return self

    def __exit__(self, *_exc) -> None:
        if self.created and [p.name for p in self.out.iterdir()] == [LOCK]:
            (self.out / LOCK).unlink()
            self.out.rmdir()
        os.close(self.fd)
