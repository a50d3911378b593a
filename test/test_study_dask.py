"""The study on dask.distributed (experiments/study_runner.py): a 2-worker LocalCluster gives
the in-process numbers to the bit; a worker killed mid-study has its chunk redone, nothing lost
or counted twice; an unreachable scheduler is one line, within 10 s."""
import os
import signal
import socket
import time
from pathlib import Path

import pytest

distributed = pytest.importorskip('distributed', reason='dask.distributed (requirements.txt)')

from mr_actuator_ros.experiments import study as S  # noqa: E402
from mr_actuator_ros.experiments.study_runner import (SchedulerUnreachable, connect,  # noqa: E402
                                                      run_chunks)
from mr_actuator_ros.model import load_plant_params  # noqa: E402

SMALL = Path(__file__).parent / 'data' / 'study_small.yaml'
DRAWS = 4


def _strip(draws):
    return [{k: v for k, v in d.items() if k != 'wall_s'} for d in draws]


@pytest.fixture(scope='module')
def spec():
    return S.load_study_spec(SMALL)


@pytest.fixture(scope='module')
def in_process(spec):
    return run_chunks(spec, 11, DRAWS, workers=0, pp0=load_plant_params())


@pytest.fixture()
def cluster():
    c = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                 dashboard_address=None, silence_logs=50)
    client = distributed.Client(c)
    yield client
    client.close()
    c.close()


def test_two_local_workers_give_the_in_process_results_to_the_bit(spec, in_process, cluster):
    got = run_chunks(spec, 11, DRAWS, client=cluster, pp0=load_plant_params())
    assert _strip(got) == _strip(in_process)


# a cluster and a study of its own, 15-30 s: long (the two local workers' test stays fast)
@pytest.mark.long
def test_a_worker_killed_mid_study_has_its_chunk_redone(spec, in_process, cluster):
    """SIGKILL the process of a worker running a chunk: the scheduler marks the chunk
    suspicious and runs it again elsewhere; every draw comes back once, as in process."""
    killed = {}

    def kill_one(client, futures):
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            busy = [w for w, keys in client.processing().items() if keys]
            if busy:
                pids = client.run(os.getpid, workers=[busy[0]])
                killed['pid'] = pids[busy[0]]
                os.kill(killed['pid'], signal.SIGKILL)
                break
            time.sleep(0.05)
        while time.monotonic() < deadline:       # the scheduler has seen the loss
            lost = client.run_on_scheduler(lambda dask_scheduler: sum(
                ts.suspicious for ts in dask_scheduler.tasks.values()))
            if lost:
                killed['suspicious'] = lost
                return
            time.sleep(0.05)

    got = run_chunks(spec, 11, DRAWS, client=cluster, pp0=load_plant_params(),
                     on_submitted=kill_one)
    assert killed.get('pid') and killed.get('suspicious', 0) >= 1, killed
    assert killed['pid'] not in cluster.run(os.getpid).values()      # the nanny started another
    assert [d['draw'] for d in got] == list(range(DRAWS))
    assert _strip(got) == _strip(in_process)


def test_an_unreachable_scheduler_is_one_line_within_10_s(capsys, monkeypatch):
    with socket.socket() as s:                     # a port nobody listens on
        s.bind(('127.0.0.1', 0))
        port = s.getsockname()[1]
    t0 = time.monotonic()
    with pytest.raises(SchedulerUnreachable, match=f'127.0.0.1:{port}'):
        connect(f'tcp://127.0.0.1:{port}')
    assert time.monotonic() - t0 < 10.0
    from mr_actuator_ros.experiments import study_runner
    from mr_actuator_ros.tools import study as tool
    # the command's one-line refusal; its timeout was judged just above, so a shorter one here
    monkeypatch.setattr(study_runner, 'CONNECT_TIMEOUT_S', 1.0)
    assert tool.main(['--scheduler', f'tcp://127.0.0.1:{port}', '--draws', '1',
                      '--config', str(SMALL), '--out', '/nonexistent/unused']) == 1
    err = capsys.readouterr().err.strip()
    assert '\n' not in err and 'not reachable' in err
    with pytest.raises(SchedulerUnreachable, match='not an address'):
        connect('scheduler-host-without-port')


# a cluster and a study of its own, 15-30 s: long (the two local workers' test stays fast)
@pytest.mark.long
def test_a_study_on_a_scheduler_and_worker_started_by_their_commands(spec, in_process, tmp_path):
    """`dask scheduler` and `dask worker` as separate processes (docs/usage.md), then
    `mr_arm study --scheduler`: the in-process numbers to the bit."""
    import json
    import subprocess
    import sys
    sched_file = tmp_path / 'scheduler.json'
    cli = [sys.executable, '-m']
    procs = [subprocess.Popen(
        [*cli, 'distributed.cli.dask_scheduler', '--host', '127.0.0.1', '--port', '0',
         '--no-dashboard', '--scheduler-file', str(sched_file)],
        stderr=subprocess.DEVNULL, start_new_session=True)]
    try:
        deadline = time.monotonic() + 60
        while not sched_file.exists() and time.monotonic() < deadline:
            time.sleep(0.1)
        addr = json.loads(sched_file.read_text())['address']
        procs.append(subprocess.Popen(
            [*cli, 'distributed.cli.dask_worker', addr, '--nworkers', '2', '--nthreads', '1',
             '--no-dashboard'], stderr=subprocess.DEVNULL, start_new_session=True))
        with distributed.Client(addr, timeout='30s') as c:
            c.wait_for_workers(2, timeout=60)
        from mr_actuator_ros.tools import study as tool
        out = tmp_path / 'study'
        assert tool.main(['--scheduler', addr, '--draws', str(DRAWS), '--seed', '11',
                          '--config', str(SMALL), '--out', str(out)]) == 0
        got = json.loads((out / 'study.json').read_text())
        assert _strip(got['draws']) == json.loads(json.dumps(_strip(in_process)))
        assert (out / 'study.png').stat().st_size > 10_000
        s = got['summary']['1dof_multisine_250hz']
        assert s['draws'] == DRAWS and got['cost']['where'] == addr
    finally:
        for p in reversed(procs):          # each in a session of its own: the nannies' children
            _signal_group(p, signal.SIGTERM)
        for p in reversed(procs):
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                _signal_group(p, signal.SIGKILL)
                p.wait()


def _signal_group(proc, sig):
    try:
        os.killpg(proc.pid, sig)
    except ProcessLookupError:
        pass
