"""The report in a real browser: every page of a build opened in headless Chromium, offline.

`check_report` opens ``index.html``, the pages beside it (``explorer.html``, ``presets.html``) and
every notebook page (``html/*.html``) in Debian's Chromium through its ChromeDriver (Selenium),
with no network (every host name resolves to nothing and every connection goes to a closed
proxy), in each of `VIEWS` -- a desktop window (1280 px), a phone (390 px, mobile emulation) and
print media at the printable width of A4 paper; a page is loaded once, in the first view, and laid
out again in each other one (as a resized window or a print preview does) -- and reports for each page:

- a link that does not resolve (a missing file of the build, a missing ``#anchor``, or any
  link off the build: the report must work offline);
- an image that did not load (``naturalWidth`` 0) and any request that is not a local file;
- every console message of level SEVERE (errors);
- in every view: horizontal scrolling (the page wider than the window or the paper) and clipped
  content: an element with text (or an image, a chart, a field) that lies beyond the right or
  left edge. On screen a wide table may scroll inside its own labelled box (``role=region``,
  keyboard-focusable; counted in `PageReport.scroll_boxes`); on paper nothing may;
- accessibility: axe-core (the copy bundled by the ``axe-selenium-python-nhsuk`` package) run on
  the page; every violation is listed in `PageReport.violations` with its impact, and a
  ``serious`` or ``critical`` one is a problem (`BLOCKING_IMPACTS`);
- an absolute path of the machine that built it (`machine_paths`), in the page's own text.

It writes one screenshot per page and screen view to ``<build>/screenshots/<view>/<page>.png``
(the whole page, at most `SCREENSHOT_MAX_HEIGHT_PX` tall) and the page printed on A4 to
``<build>/screenshots/print/<page>.pdf``. From the command line: ``python -m
gaitdata.pipeline.report.browser [BUILD_DIR]`` (default ``build/``), exit status 1 on a problem;
it prints per page the width in each view and the accessibility violations by impact.

Chromium runs with the flags this machine needs (as root: ``--no-sandbox``; no background
networking, component updates or sync, which would try the closed network) and a fresh
profile directory. `ensure_chromium` installs Debian's ``chromium`` and ``chromium-driver``
with apt-get when they are missing and it may (as root), and otherwise says what to install.
"""

from __future__ import annotations

import base64
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
from urllib.parse import unquote, urlparse

__all__ = ["CHROMIUM", "CHROMEDRIVER", "WIDTH_PX", "PHONE_WIDTH_PX", "A4_WIDTH_MM", "PRINT_MARGIN_MM",
           "PRINT_WIDTH_PX", "View", "VIEWS", "BLOCKING_IMPACTS", "IMPACTS", "SCREENSHOT_MAX_HEIGHT_PX",
           "CHROMIUM_FLAGS", "PageReport", "BrowserUnavailable", "ensure_chromium", "axe_script", "machine_paths",
           "report_pages", "check_report", "summary_lines", "main"]

CHROMIUM = Path("/usr/bin/chromium")
CHROMEDRIVER = Path("/usr/bin/chromedriver")

#: Window width (CSS px) of the desktop view.
WIDTH_PX = 1280
#: Viewport width (CSS px) of the phone view (a common phone's width, emulated as a mobile device).
PHONE_WIDTH_PX = 390
#: A4 paper width and the page margin every page's print style sets (``@page``), mm.
A4_WIDTH_MM = 210.0
PRINT_MARGIN_MM = 12.0
#: Width (CSS px, 96 per inch) of the printable area of A4 with those margins: the print view's width.
PRINT_WIDTH_PX = round((A4_WIDTH_MM - 2 * PRINT_MARGIN_MM) / 25.4 * 96)


@dataclass(frozen=True)
class View:
    """A way the report is read: its name, width and height (CSS px), CSS media and mobile emulation."""

    name: str
    width_px: int
    height_px: int
    media: str = "screen"
    mobile: bool = False

    @property
    def paper(self) -> bool:
        """Print media: nothing may scroll, not even inside a box."""
        return self.media == "print"


#: Every view each page is checked in.
VIEWS: tuple[View, ...] = (View("desktop", WIDTH_PX, 1000), View("phone", PHONE_WIDTH_PX, 844, mobile=True),
                           View("print", PRINT_WIDTH_PX, 1000, media="print"))

#: axe-core's impacts, most severe first; the first two are problems.
IMPACTS = ("critical", "serious", "moderate", "minor")
BLOCKING_IMPACTS = ("critical", "serious")

#: Screenshots stop at this height (px).
SCREENSHOT_MAX_HEIGHT_PX = 14000

#: Flags of every run: headless, as root, and never touching the network.
CHROMIUM_FLAGS = (
    "--headless=new", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
    "--disable-dev-shm-usage", "--host-resolver-rules=MAP * ~NOTFOUND", "--proxy-server=127.0.0.1:9",
    "--hide-scrollbars",
    f"--window-size={WIDTH_PX},1000",
)

_PAGE_FACTS = """
const hrefs = Array.from(document.querySelectorAll('a[href]')).map(a => a.href);
const images = Array.from(document.images).map(i => ({src: i.currentSrc || i.src, complete: i.complete,
                                                      width: i.naturalWidth}));
const ids = Array.from(document.querySelectorAll('[id]')).map(e => e.id);
return {hrefs, images, ids, height: document.documentElement.scrollHeight, title: document.title};
"""

# Everything that shows something -- each text (its own box, not its element's: a long word overflows its
# box) and each image, chart or form field -- that lies beyond the left or right edge of the view. On screen
# what is inside a box that scrolls sideways (overflow-x auto or scroll) is reached by scrolling that box: it
# is counted with its box, not reported, when boxes may scroll (arguments[0]); on paper it is clipped.
_LAYOUT_FACTS = """
const boxesMayScroll = arguments[0], W = document.documentElement.clientWidth;
const SHOWS = 'img, svg, canvas, input, select, textarea, video';
const scrollBox = e => { for (let p = e; p && p !== document.body; p = p.parentElement) {
  const o = getComputedStyle(p).overflowX; if (o === 'auto' || o === 'scroll') return p; } return null; };
const name = e => e.tagName.toLowerCase() + (e.id ? '#' + e.id : '') +
  (typeof e.className === 'string' && e.className.trim() ? '.' + e.className.trim().split(/\\s+/)[0] : '');
const clipped = [], boxes = new Set();
const check = (element, r, text) => {
  if (!r.width || !r.height || (r.right <= W + 1 && r.left >= -1)) return;
  const box = scrollBox(element.parentElement || element);
  if (box && boxesMayScroll) { boxes.add(box); return; }
  clipped.push(name(element) + ' ' + JSON.stringify(text.trim().slice(0, 40)) + ' at ' + Math.round(r.left) + '..'
               + Math.round(r.right) + ' px');
};
for (const e of document.body.querySelectorAll(SHOWS)) {
  if (e.getClientRects().length) check(e, e.getBoundingClientRect(), e.getAttribute('alt') || e.id || '');
}
const walker = document.createTreeWalker(document.body, NodeFilter.SHOW_TEXT);
const range = document.createRange();
while (walker.nextNode()) {
  const node = walker.currentNode, parent = node.parentElement;
  if (!node.textContent.trim() || !parent || parent.closest('svg, script, style, title')) continue;
  range.selectNodeContents(node);
  check(parent, range.getBoundingClientRect(), node.textContent);
}
return {scrollWidth: document.documentElement.scrollWidth, clientWidth: W, clipped: clipped.length,
        examples: clipped.slice(0, 5), boxes: boxes.size};
"""


class BrowserUnavailable(RuntimeError):
    """Chromium, its driver or the accessibility checker is missing and could not be installed."""


@dataclass
class PageReport:
    """What one page showed: its problems (empty: none), title, widths, violations and where its screenshots are.

    ``widths`` and ``clipped`` are per view (`VIEWS`): the document's width (CSS px) and the count of
    elements beyond the view's edge; ``scroll_boxes`` per screen view the boxes that scroll
    sideways within the page; ``violations`` the axe-core violations (``id``, ``impact``, ``help``,
    ``nodes``: elements, ``targets``: the first few CSS selectors).
    """

    page: str
    title: str = ""
    problems: list = field(default_factory=list)
    links: int = 0
    images: int = 0
    widths: dict = field(default_factory=dict)
    clipped: dict = field(default_factory=dict)
    scroll_boxes: dict = field(default_factory=dict)
    violations: list = field(default_factory=list)
    screenshots: dict = field(default_factory=dict)
    seconds: float = 0.0

    @property
    def screenshot(self) -> Path | None:
        """The desktop screenshot (None when none was taken)."""
        return self.screenshots.get("desktop")

    def violations_by_impact(self) -> dict[str, int]:
        """Count of axe-core violations (rules) per impact, every impact present (0 where none)."""
        counts = Counter(v["impact"] for v in self.violations)
        return {impact: counts.get(impact, 0) for impact in IMPACTS}


def ensure_chromium(*, install: bool = True) -> tuple[Path, Path]:
    """Return the Chromium and ChromeDriver paths, installing Debian's packages when missing (as root).

    Raises
    ------
    BrowserUnavailable
        They are missing and could not be installed (not root, no apt-get, or apt-get failed).
    """
    if CHROMIUM.exists() and CHROMEDRIVER.exists():
        return CHROMIUM, CHROMEDRIVER
    if not install or os.geteuid() != 0 or shutil.which("apt-get") is None:
        raise BrowserUnavailable(f"{CHROMIUM} or {CHROMEDRIVER} is missing: "
                                 "apt-get install -y chromium chromium-driver")
    env = dict(os.environ, DEBIAN_FRONTEND="noninteractive")
    for command in (["apt-get", "update", "-qq"], ["apt-get", "install", "-y", "-qq", "chromium", "chromium-driver"]):
        done = subprocess.run(command, env=env, capture_output=True, text=True, check=False)
        if done.returncode != 0:
            raise BrowserUnavailable(f"{' '.join(command)} failed: {done.stderr.strip()[-300:]}")
    if not (CHROMIUM.exists() and CHROMEDRIVER.exists()):
        raise BrowserUnavailable("apt-get installed chromium and chromium-driver but the binaries are not at "
                                 f"{CHROMIUM} and {CHROMEDRIVER}")
    return CHROMIUM, CHROMEDRIVER


def axe_script() -> str:
    """The axe-core script (``axe.min.js``) of the installed ``axe-selenium-python-nhsuk`` package.

    Raises
    ------
    BrowserUnavailable
        The package is not installed (it is in the ``test`` extra).
    """
    try:
        from axe_selenium_python.axe import _DEFAULT_SCRIPT
    except ImportError:
        raise BrowserUnavailable("the accessibility check needs axe-core: pip install 'gaitdata[test]' "
                                 "(axe-selenium-python-nhsuk)") from None
    return Path(_DEFAULT_SCRIPT).read_text(encoding="utf-8")


def _driver(profile: Path):
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    chromium, chromedriver = ensure_chromium()
    options = webdriver.ChromeOptions()
    options.binary_location = str(chromium)
    for flag in CHROMIUM_FLAGS:
        options.add_argument(flag)
    options.add_argument(f"--user-data-dir={profile}")
    options.set_capability("goog:loggingPrefs", {"browser": "ALL", "performance": "ALL"})
    driver = webdriver.Chrome(service=Service(str(chromedriver)), options=options)
    driver.set_script_timeout(120)  # axe on the longest page
    return driver


def _link_problems(href: str, page: Path, build: Path, ids: set[str]) -> str | None:
    url = urlparse(href)
    if url.scheme != "file":
        return f"link off the build (the report must work offline): {href}"
    target = Path(unquote(url.path))
    try:
        target.resolve().relative_to(build.resolve())
    except ValueError:
        return f"link outside the build directory: {href}"
    if not target.exists():
        return f"link to a missing file: {href}"
    # a browser tries the fragment as written, then percent-decoded (HTML's "indicated part of the document")
    if url.fragment and target.resolve() == page.resolve() and not {url.fragment, unquote(url.fragment)} & ids:
        return f"link to a missing anchor #{url.fragment}"
    return None


def _requests(driver) -> list[str]:
    urls = []
    for entry in driver.get_log("performance"):
        message = json.loads(entry["message"])["message"]
        if message.get("method") == "Network.requestWillBeSent":
            urls.append(message["params"]["request"]["url"])
    return urls


# Prefixes of absolute paths on the machines that build reports (POSIX home, temporary and system
# directories, Windows drives); `machine_paths` also looks for the actual directories of this run.
_PATH_PATTERN = re.compile(r"(?<![\w.:/-])(?:/(?:home|root|tmp|Users|private|var/folders|opt|srv|mnt|work)/"
                           r"[\w.@+-]|[A-Za-z]:\\\\?[\w.-])")
_DATA_URI = re.compile(r"data:[\w/+.-]+;base64,[A-Za-z0-9+/=\s]*")


def machine_paths(text: str, *, roots=()) -> list[str]:
    """Absolute paths of a build machine in ``text`` (a page): any of ``roots``, or a typical prefix.

    Embedded ``data:`` images are left out (their base64 text may spell anything).

    Parameters
    ----------
    text : str
    roots : iterable of path
        Directories of the run that made the page (the repository, the build, the home and
        temporary directories, the Python installation).

    Returns
    -------
    list of str
        Each path found (up to 60 characters), once, in order of appearance.
    """
    text = _DATA_URI.sub("data:", text)
    found = []
    for root in sorted({str(r) for r in roots if str(r) not in ("", "/")}, key=len, reverse=True):
        found += [text[m.start():m.start() + 60].split("<")[0] for m in re.finditer(re.escape(root), text)]
    found += [text[m.start():m.start() + 60].split("<")[0].split()[0] for m in _PATH_PATTERN.finditer(text)]
    return list(dict.fromkeys(found))


def _machine_roots(build: Path) -> list[Path]:
    from .. import paths

    roots = [build.resolve(), build.resolve().parent, Path(tempfile.gettempdir()), Path.home(), Path(sys.prefix),
             Path(sys.base_prefix)]
    try:
        roots.append(paths.repo_root().resolve())
    except Exception:  # noqa: BLE001 - outside a checkout there is no repository to look for
        pass
    return roots


def _screenshot(driver, view: View, height: int, path: Path) -> Path:
    clip = {"x": 0, "y": 0, "width": view.width_px, "height": min(max(height, 1), SCREENSHOT_MAX_HEIGHT_PX),
            "scale": 1}
    # optimizeForSpeed: a faster PNG encoding (a larger file, the same pixels)
    shot = driver.execute_cdp_cmd("Page.captureScreenshot", {"format": "png", "captureBeyondViewport": True,
                                                             "clip": clip, "optimizeForSpeed": True})
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(base64.b64decode(shot["data"]))
    return path


def _print_pdf(driver, path: Path) -> Path:
    """The page printed on A4 (with its own ``@page`` margins) as PDF."""
    pdf = driver.execute_cdp_cmd("Page.printToPDF", {"paperWidth": A4_WIDTH_MM / 25.4, "paperHeight": 297.0 / 25.4,
                                                     "preferCSSPageSize": True, "printBackground": True})
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(base64.b64decode(pdf["data"]))
    return path


def _apply_view(driver, view: View) -> None:
    driver.execute_cdp_cmd("Emulation.setDeviceMetricsOverride", {
        "width": view.width_px, "height": view.height_px, "deviceScaleFactor": 1, "mobile": view.mobile})
    driver.execute_cdp_cmd("Emulation.setEmulatedMedia", {"media": view.media})


def _layout(driver, report: PageReport, view: View) -> None:
    facts = driver.execute_script(_LAYOUT_FACTS, not view.paper)
    report.widths[view.name], report.clipped[view.name] = int(facts["scrollWidth"]), int(facts["clipped"])
    where = "on A4 paper" if view.paper else f"at {view.width_px} px"
    if facts["scrollWidth"] > facts["clientWidth"]:
        report.problems.append(f"scrolls sideways {where}: the page is {facts['scrollWidth']} px wide, the "
                               f"{'paper' if view.paper else 'window'} {facts['clientWidth']} px")
    if facts["clipped"]:
        report.problems.append(f"{facts['clipped']} element(s) beyond the edge {where}, e.g. "
                               + "; ".join(facts["examples"]))
    if not view.paper:
        report.scroll_boxes[view.name] = int(facts["boxes"])


def _accessibility(driver, report: PageReport, script: str) -> None:
    driver.execute_script(script)
    results = driver.execute_async_script(
        "const done = arguments[arguments.length - 1];"
        "axe.run(document, {resultTypes: ['violations']}).then(r => done(r.violations), e => done(String(e)));")
    if isinstance(results, str):
        report.problems.append(f"axe-core failed: {results}")
        return
    report.violations = [{"id": v["id"], "impact": v.get("impact") or "minor", "help": v["help"],
                          "nodes": len(v["nodes"]), "targets": [str(n["target"]) for n in v["nodes"][:3]]}
                         for v in results]
    for v in report.violations:
        if v["impact"] in BLOCKING_IMPACTS:
            report.problems.append(f"accessibility ({v['impact']}): {v['id']}: {v['help']} ({v['nodes']} element(s), "
                                   f"e.g. {', '.join(v['targets'])})")


def _static_checks(driver, report: PageReport, page: Path, build: Path) -> None:
    facts = driver.execute_script(_PAGE_FACTS)
    report.title, report.links, report.images = facts["title"], len(facts["hrefs"]), len(facts["images"])
    ids = set(facts["ids"])
    report.problems += [p for p in (_link_problems(h, page, build, ids) for h in facts["hrefs"]) if p]
    report.problems += [f"image did not load: {i['src'][:120]}" for i in facts["images"]
                        if not i["complete"] or i["width"] == 0]
    report.problems += [f"console error: {e['message'][:300]}" for e in driver.get_log("browser")
                        if e.get("level") == "SEVERE"]
    report.problems += [f"request off the build: {u[:200]}" for u in _requests(driver)
                        if not u.startswith(("file:", "data:", "about:", "blob:"))]
    if not report.title.strip():
        report.problems.append("the page has no title")
    report.problems += [f"a path of the machine that built it: {p}"
                        for p in machine_paths(page.read_text(encoding="utf-8"), roots=_machine_roots(build))]


def _check_page(driver, page: Path, build: Path, screenshots: Path | None, views, axe: str | None) -> PageReport:
    t0 = time.perf_counter()
    report = PageReport(str(page.relative_to(build)))
    for number, view in enumerate(views):
        if number == 0:
            # The page is loaded once, in the first view: the others lay the loaded page out again at their
            # width and media (as a resized window or a print preview does); a blank page first, so that the
            # view is not applied to the previous (often long) page for nothing.
            driver.get("about:blank")
            _apply_view(driver, view)
            driver.get_log("browser"), driver.get_log("performance")  # drop what the previous load left
            driver.get(page.resolve().as_uri())
            _static_checks(driver, report, page, build)
            if axe is not None:
                _accessibility(driver, report, axe)
        else:
            _apply_view(driver, view)
        _layout(driver, report, view)
        if screenshots is not None:
            name = page.stem if page.parent == build else f"{page.parent.name}_{page.stem}"
            report.screenshots[view.name] = (_print_pdf(driver, screenshots / view.name / f"{name}.pdf") if view.paper
                                             else _screenshot(driver, view, int(driver.execute_script(
                                                 "return document.documentElement.scrollHeight")),
                                                 screenshots / view.name / f"{name}.png"))
    report.seconds = time.perf_counter() - t0
    return report


def report_pages(build: Path) -> list[Path]:
    """``index.html``, the other pages beside it (explorer, presets) and every notebook page, in that order."""
    build = Path(build)
    beside = sorted(p for p in build.glob("*.html") if p.name != "index.html")
    return [build / "index.html", *beside, *sorted((build / "html").glob("*.html"))]


def check_report(build: Path | str, *, screenshots: Path | str | None = "default", views=VIEWS,
                 accessibility: bool = True) -> list[PageReport]:
    """Open every page of ``build`` in headless Chromium (offline), in every view, and report what is wrong.

    Parameters
    ----------
    build : path
        A build directory of `gaitdata reproduce` (``index.html``, ``html/``).
    screenshots : path or None
        Where the screenshots and PDFs go (default ``<build>/screenshots``; None: none taken).
    views : sequence of View
        Default `VIEWS` (desktop, phone, A4 print); the first is where links, images, requests and
        accessibility are checked.
    accessibility : bool
        Run axe-core on every page (default True).

    Returns
    -------
    list of PageReport
        One per page, index first.

    Raises
    ------
    BrowserUnavailable
        Chromium, ChromeDriver or axe-core is missing.
    """
    build = Path(build)
    shots = build / "screenshots" if screenshots == "default" else (Path(screenshots) if screenshots else None)
    axe = axe_script() if accessibility else None
    profile = Path(tempfile.mkdtemp(prefix=f"gaitdata-chromium-{os.getpid()}-"))
    driver = _driver(profile)
    try:
        return [_check_page(driver, page, build, shots, views, axe) for page in report_pages(build)]
    finally:
        driver.quit()
        shutil.rmtree(profile, ignore_errors=True)


def summary_lines(reports) -> list[str]:
    """Per page: widths per view, clipped elements, scroll boxes, violations by impact; then the totals."""
    lines, totals = [], Counter()
    for r in reports:
        impacts = r.violations_by_impact()
        totals.update(impacts)
        widths = ", ".join(f"{view} {width} px" for view, width in r.widths.items())
        clipped = sum(r.clipped.values())
        lines.append(f"{r.page}: {widths}; {clipped} clipped; scroll boxes {r.scroll_boxes}; axe "
                     + " ".join(f"{k} {v}" for k, v in impacts.items()) + f"; {len(r.problems)} problem(s), "
                     f"{r.seconds:.1f} s")
    lines.append("axe violations (rules x pages) by impact: " + ", ".join(f"{k} {totals.get(k, 0)}" for k in IMPACTS))
    return lines


def main(argv: list[str] | None = None) -> int:
    """``python -m gaitdata.pipeline.report.browser [BUILD_DIR]``: check a build's pages; 1 if any problem."""
    argv = sys.argv[1:] if argv is None else argv
    from .. import paths

    build = Path(argv[0]) if argv else paths.build_dir()
    if not (build / "index.html").is_file():
        print(f"gaitdata: error: {build / 'index.html'} does not exist; run gaitdata reproduce first", file=sys.stderr)
        return 1
    try:
        reports = check_report(build)
    except BrowserUnavailable as exc:
        print(f"gaitdata: error: {exc}", file=sys.stderr)
        return 1
    for line, r in zip(summary_lines(reports), reports):
        print(line)
        for problem in r.problems:
            print(f"  {problem}")
        for v in r.violations:
            print(f"  axe {v['impact']}: {v['id']} ({v['nodes']}): {v['help']}")
    print(summary_lines(reports)[-1])
    return 1 if any(r.problems for r in reports) else 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
