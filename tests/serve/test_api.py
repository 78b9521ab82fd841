"""The playground's JSON API against a real server: the answers a page
relies on, and the classroom's bounds (size cap, the server's time limit,
a full queue, Stop, a worker over its CPU limit), bad input always a
positioned error or a 4xx answer, never a server error."""

from __future__ import annotations

import asyncio
import json
import urllib.request

import pytest

from planner.errors import PlannerError
from planner.pddl import parse_domain
from tests.serve.conftest import request


def example(server: str, key: str) -> dict:
    status, body = request(server, f"/api/examples/{key}")
    assert status == 200
    return body


def test_the_menu_starts_with_the_sussman_anomaly_and_holds_every_shipped_problem(server):
    status, menu = request(server, "/api/examples")
    keys = [e["key"] for e in menu]
    assert keys[0] == "blocksworld/p01" and "Sussman" in menu[0]["title"]
    assert {"blocksworld/p02", "briefcase/p01", "underwater/case-study",
            "underwater/case-study-windows", "domains/depots"} <= set(keys)


def test_check_and_ground_answer_on_every_shipped_example(server):
    _, menu = request(server, "/api/examples")
    for entry in menu:
        ex = example(server, entry["key"])
        if not ex["problem"]:
            continue
        status, checked = request(server, "/api/check", ex)
        assert status == 200 and checked["ok"], entry["key"]
        status, grounded = request(server, "/api/ground", ex)
        assert status == 200 and grounded["ground"]["actions"] > 0, entry["key"]
        assert len(grounded["ground"]["grounded_actions"]) == grounded["ground"]["actions"]


def test_a_broken_parenthesis_is_the_cli_s_positioned_error(server):
    ex = example(server, "blocksworld/p01")
    broken = ex["domain"].replace("(:action pick-up", "(:action (pick-up", 1)
    status, body = request(server, "/api/check", {**ex, "domain": broken})
    with pytest.raises(PlannerError) as err:
        parse_domain(broken, "domain.pddl")
    assert status == 422 and not body["ok"]
    assert body["error"]["text"] == str(err.value)           # file:line:col: message
    line = next(i for i, t in enumerate(broken.splitlines(), 1) if "(:action (pick-up" in t)
    assert body["error"]["span"]["file"] == "domain.pddl"
    assert body["error"]["span"]["line"] == line
    assert "(:action (pick-up" in body["error"]["span"]["source"]


def test_explain_stops_a_broken_plan_at_its_failing_step_and_line(server):
    ex = example(server, "blocksworld/p01")
    plan = ex["plan"].replace("(stack a b)", "(stack b a)")
    status, body = request(server, "/api/explain", {**ex, "plan": plan})
    assert status == 200
    verdict = body["verdict"]
    assert not verdict["valid"] and verdict["reason"] == "PRECONDITION" and verdict["step"] == 6
    line = plan.splitlines().index("(stack b a)") + 1
    assert verdict["line"] == line
    failing = body["steps"][-1]
    assert not failing["satisfied"] and failing["line"] == line
    assert {n["fact"] for n in failing["needs"] if not n["holds"]} == {"(clear a)", "(holding b)"}
    first = body["steps"][0]
    assert first["label"] == "(unstack c a)" and "(holding c)" in first["changed"]
    assert "(on c a)" in first["removed"]


def test_bad_requests_are_answered_with_their_reason_never_a_server_error(server):
    ex = example(server, "blocksworld/p01")
    cases = [
        ("/api/check", dict(raw=b"not json"), 400),
        ("/api/check", dict(raw=b"[1, 2]"), 400),
        ("/api/check", dict(body={"domain": 3, "problem": ""}), 400),
        ("/api/check", dict(body={"domain": ex["domain"]}), 422),         # no problem
        ("/api/check", dict(body={"domain": "(((", "problem": "x"}), 422),
        ("/api/check", dict(body={"domain": "\0\0", "problem": ""}), 422),
        ("/api/ground", dict(body={**ex, "problem": ex["problem"].replace("(on a b)", "(on a z)")}),
         422),
        ("/api/explain", dict(body={**ex, "plan": "(fly a b"}), 422),
        ("/api/explain", dict(body={**ex, "plan": "(pick-up q)"}), 200),  # an invalid plan
        ("/api/solve", dict(body={**ex, "time_limit": "soon"}), 400),
        ("/api/solve", dict(body={**ex, "time_limit": -1}), 400),
        ("/api/solve/solve-99999/events", dict(), 404),
        ("/api/chart?format=gif", dict(body={**ex, "plan": ex["plan"]}), 400),
    ]
    for path, kwargs, expected in cases:
        status, body = request(server, path, **kwargs)
        assert status == expected, (path, kwargs, body)
        if status != 200:
            assert body["error"]["text"], path
    status, body = request(server, "/api/ground", cases[6][1]["body"])
    assert body["error"]["text"].startswith("problem.pddl:")   # positioned, as the CLI


def test_a_request_over_the_size_cap_is_refused(server):
    status, body = request(server, "/api/check", {"domain": "x" * 1_100_000, "problem": ""})
    assert status == 413 and "larger than the server accepts" in body["error"]["text"]


def test_the_server_caps_the_time_limit_and_stop_keeps_the_best_plan(server):
    ex = example(server, "underwater/case-study")
    status, job = request(server, "/api/solve", {**ex, "time_limit": 1000})
    assert status == 200 and job["time_limit"] == 20     # the server's --max-time
    events = []
    with urllib.request.urlopen(f"{server}/api/solve/{job['id']}/events", timeout=60) as resp:
        for line in resp:
            line = line.decode().strip()
            if not line.startswith("data:"):
                continue
            events.append(json.loads(line[5:]))
            if events[-1]["type"] == "plan" and sum(e["type"] == "plan" for e in events) == 1:
                request(server, f"/api/solve/{job['id']}/stop", {})
    done = events[-1]
    assert done["type"] == "done" and done["result"]["solved"], done
    assert done["result"]["stop_reason"] != "time limit"
    assert done["result"]["seconds"] < 20


def _post(app, path: str, body: dict) -> tuple[int, dict]:
    """One POST straight to the ASGI application (no server, no lifespan)."""
    sent = [{"type": "http.request", "body": json.dumps(body).encode(), "more_body": False}]
    out: dict = {"body": b""}

    async def receive():
        return sent.pop(0) if sent else {"type": "http.disconnect"}

    async def send(message):
        if message["type"] == "http.response.start":
            out["status"] = message["status"]
        elif message["type"] == "http.response.body":
            out["body"] += message.get("body", b"")

    scope = {"type": "http", "asgi": {"version": "3.0"}, "http_version": "1.1",
             "method": "POST", "scheme": "http", "path": path, "raw_path": path.encode(),
             "query_string": b"", "root_path": "",
             "headers": [(b"content-type", b"application/json")],
             "client": ("127.0.0.1", 1), "server": ("127.0.0.1", 80)}
    asyncio.run(app(scope, receive, send))
    return out["status"], json.loads(out["body"])


def test_a_full_queue_is_answered_busy():
    from planner.serve.app import Settings, create_app

    app = create_app(Settings(solvers=1, max_queue=2, warm=False, examples=()))
    body = {"domain": "(define (domain d))", "problem": "", "time_limit": 1}
    answers = [_post(app, "/api/solve", body) for _ in range(3)]  # no worker takes a job
    assert [status for status, _ in answers] == [200, 200, 503]
    assert [a.get("position") for _, a in answers[:2]] == [1, 2]
    assert "busy" in answers[2][1]["error"]["text"]


def test_a_worker_over_its_cpu_limit_is_replaced_and_the_next_job_runs(server):
    from planner.serve.workers import KILLED, Job, Limits, Pool

    ex = example(server, "underwater/case-study")
    pool = Pool("t", 1, Limits(memory_mb=3072, cpu_seconds=1, wall_seconds=30))
    pool.start()

    async def run() -> tuple[dict, dict]:
        loop = asyncio.get_running_loop()
        hog = pool.submit(Job("solve", {**ex, "time_limit": 15}, loop))
        after = pool.submit(Job("check", ex, loop))
        return await hog.result(120), await after.result(120)

    try:
        hog, after = asyncio.run(run())
    finally:
        pool.close()
    assert hog["type"] == "error" and hog["error"]["text"] == KILLED
    assert after["type"] == "done" and after["result"]["ok"]
