"""The playground in a real browser (headless Chromium, Debian's package,
through Playwright): what a student does in a first lesson, checked on the
page, and every plan the page shows checked by VAL.

``PLANNER_SCREENSHOT=docs/playground.png`` makes the last test save the
README's screenshot there (otherwise into the test's temporary folder).
"""

from __future__ import annotations

import os
import re

import pytest

from tests.conftest import ROOT, run_val

SUSSMAN = (ROOT / "domains" / "blocksworld.pddl", ROOT / "problems" / "blocksworld" / "p01.pddl")
CASE_STUDY = (ROOT / "domains" / "underwater.pddl",
              ROOT / "problems" / "underwater" / "case-study.pddl")


@pytest.fixture
def page(server, browser):
    context = browser.new_context(viewport={"width": 1400, "height": 900})
    pg = context.new_page()
    pg.set_default_timeout(60_000)
    pg.goto(server + "/")
    pg.wait_for_selector("body[data-ready='1']")
    yield pg
    context.close()


def editor(pg, name: str):
    return pg.locator(f"#ed-{name} textarea")


def status_shows(pg, text: str, timeout: float = 60_000) -> str:
    pg.wait_for_function("t => document.querySelector('#status').textContent.includes(t)",
                         arg=text, timeout=timeout)
    return pg.locator("#status").inner_text()


def test_a_broken_parenthesis_is_marked_at_its_line(page):
    assert page.locator("#examples").input_value() == "blocksworld/p01"
    domain = editor(page, "domain").input_value()
    assert "(define (domain blocksworld)" in domain
    broken = domain.replace("(:action pick-up", "(:action (pick-up", 1)
    line = next(i for i, t in enumerate(broken.splitlines(), 1) if "(:action (pick-up" in t)
    editor(page, "domain").fill(broken)
    page.click("#check")
    message = page.locator("#messages li.error")
    message.wait_for()
    assert message.inner_text().startswith(f"domain.pddl:{line}:")
    mark = page.locator(f"#ed-domain .gutter div.error[data-line='{line}']")
    assert mark.count() == 1 and "unexpected" in mark.get_attribute("title")
    message.click()                                     # the editor goes to the spot
    selected = page.evaluate("() => { const a = document.querySelector('#ed-domain textarea');"
                             " return a.value.slice(0, a.selectionStart).split('\\n').length; }")
    assert selected == line


def test_files_opened_go_to_the_editor_their_text_says(page):
    files = [ROOT / "domains" / "briefcase.pddl", ROOT / "problems" / "briefcase" / "p01.pddl",
             ROOT / "problems" / "underwater" / "case-study.plan"]
    page.set_input_files("#files", [str(f) for f in files])
    status_shows(page, "Files opened")
    for name, f in zip(("domain", "problem", "plan"), files):
        assert editor(page, name).input_value() == f.read_text()
    page.click("#check")
    status_shows(page, "no errors")


def test_ground_lists_the_grounded_actions(page):
    page.click("#ground")
    page.locator("#ground-table").wait_for()
    assert re.search(r"Grounded: 3 objects, \d+ facts, 0 fluents, \d+ actions",
                     page.locator("#status").inner_text())
    assert "(pick-up a)" in page.locator("#grounded").inner_text()


def test_explain_walks_a_broken_plan_to_its_failing_step(page):
    plan = editor(page, "plan").input_value().replace("(stack a b)", "(stack b a)")
    editor(page, "plan").fill(plan)
    page.click("#explain")
    assert "INVALID" in status_shows(page, "INVALID")
    assert "step 6: (stack b a)" in page.locator("#step-title").inner_text()
    missing = page.locator("#step-body .fact.missing").all_inner_texts()
    assert any("(clear a)" in m for m in missing) and any("(holding b)" in m for m in missing)
    line = plan.splitlines().index("(stack b a)") + 1
    assert page.locator(f"#ed-plan .gutter div.error[data-line='{line}']").count() == 1
    page.click("#prev")
    assert "step 5: (pick-up a)" in page.locator("#step-title").inner_text()
    assert "(holding a)" in page.locator("#step-body .fact.changed").all_inner_texts()
    page.click("#next")
    assert "step 6" in page.locator("#step-title").inner_text()


def test_solve_shows_a_valid_plan_then_a_gantt_chart(page, tmp_path):
    page.fill("#time-limit", "2")
    page.click("#solve")
    status_shows(page, "VALID plan")
    plan = editor(page, "plan").input_value()
    assert run_val(*SUSSMAN, plan).valid, plan

    page.select_option("#examples", "underwater/case-study")
    status_shows(page, "loaded")
    page.fill("#time-limit", "3")
    page.click("#solve")
    text = status_shows(page, "VALID plan")
    assert "first plan after" in text
    page.wait_for_function("() => { const g = document.querySelector('#gantt');"
                           " return g && g.complete && g.naturalWidth > 0; }")
    assert run_val(*CASE_STUDY, editor(page, "plan").input_value()).valid
    shot = os.environ.get("PLANNER_SCREENSHOT") or str(tmp_path / "playground.png")
    page.screenshot(path=shot, full_page=True)
