"""The e2e harness itself: the browser talks only to loopback and reports page errors."""

from __future__ import annotations

import pytest

pytestmark = pytest.mark.e2e


def test_browser_resolves_nothing_but_loopback(page, serve_html):
    page.goto(serve_html("<title>local</title><p>ok</p>"))
    assert page.title() == "local"
    with pytest.raises(Exception, match="ERR_NAME_NOT_RESOLVED"):
        page.goto("http://example.com/", timeout=5_000)


@pytest.mark.slow
def test_page_errors_are_captured(page, serve_html, browser_errors):
    page.goto(serve_html("<script>console.error('loud'); throw new Error('boom')</script>"))
    page.wait_for_timeout(100)
    assert any("boom" in m for m in browser_errors.messages)
    assert any("loud" in m for m in browser_errors.messages)
    browser_errors.expect("boom|loud")  # both were provoked here; anything else fails the test
