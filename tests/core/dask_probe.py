"""What a Dask scheduler started apart from edt knows, asked by a client in a process of its own
(a Client left half-made in the test's process can deadlock the next one's start in its
finaliser): ``python dask_probe.py ADDRESS QUESTION [ARG]`` prints one JSON document.

- ``workers N``: waits (up to 120 s) for N workers, then ``{worker address: worker pid}``;
- ``processing``: ``{worker pid: [keys the scheduler has given it and not got back]}``;
- ``story KEY``: the scheduler's transitions of KEY, ``[[start, finish, stimulus id], ...]``.
"""

import json
import os
import subprocess
import sys

TIMEOUT_S = 120.0


def _workers(client, count: str) -> dict:
    client.wait_for_workers(int(count), timeout=TIMEOUT_S)
    return client.run(os.getpid)


def _processing(client) -> dict:
    pids = client.run(os.getpid)
    held = client.processing()
    return {str(pids[address]): list(keys) for address, keys in held.items() if address in pids}


def _story(client, key: str) -> list:
    def story(dask_scheduler, key=key):
        return [[entry[1], entry[2], entry[4]] for entry in dask_scheduler.story(key)]

    return client.run_on_scheduler(story)


def main(address: str, question: str, *args: str) -> None:
    from dask.distributed import Client

    client = Client(address, timeout=30)
    answer = {"workers": _workers, "processing": _processing, "story": _story}[question](client, *args)
    print(json.dumps(answer), flush=True)
    os._exit(0)  # no finaliser: the answer is out


def ask(address: str, question: str, *args: str, env: dict | None = None):
    """The probe's answer (its own process; AssertionError with its output if it failed)."""
    proc = subprocess.run([sys.executable, __file__, address, question, *args], capture_output=True,
                          text=True, timeout=TIMEOUT_S + 60.0, env=env)
    assert proc.returncode == 0 and proc.stdout.strip(), proc.stderr
    return json.loads(proc.stdout.strip().splitlines()[-1])


if __name__ == "__main__":
    main(*sys.argv[1:])
