"""Each FMU's documentation/index.html stands alone (fmu-build/src/docs.rs): every link is
an anchor of the page or an absolute web address, none points into the source tree, and
its coupling recipe has the connections of the closed-loop systems."""

import xml.etree.ElementTree as ET
import zipfile
from html.parser import HTMLParser

import pytest

from conftest import FMU_DIR, SSD_NS as NS

SSP_DIR = FMU_DIR.parent / "ssp"
FMUS = sorted(FMU_DIR.glob("*.fmu")) + sorted((SSP_DIR / "fmu").glob("*.fmu"))


class Page(HTMLParser):
    """The ids, the hrefs and the coupling table's rows of a page."""

    def __init__(self, html):
        super().__init__()
        self.ids, self.hrefs, self.rows = set(), [], []
        self._section, self._cells, self._cell = None, None, None
        self.feed(html)

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if "id" in a:
            self.ids.add(a["id"])
        if tag == "a" and "href" in a:
            self.hrefs.append(a["href"])
        if tag in ("h2", "h1"):
            self._section = a.get("id")
        if self._section == "coupling":
            if tag == "tr":
                self._cells = []
            elif tag == "td":
                self._cell = ""

    def handle_data(self, data):
        if self._cell is not None:
            self._cell += data

    def handle_endtag(self, tag):
        if tag == "td" and self._cell is not None:
            self._cells.append(self._cell.strip())
            self._cell = None
        elif tag == "tr" and self._cells:
            self.rows.append(tuple(self._cells))
            self._cells = None


def page(fmu):
    with zipfile.ZipFile(fmu) as z:
        html = z.read("documentation/index.html").decode()
        identifier = ET.fromstring(z.read("modelDescription.xml")).find("CoSimulation").get("modelIdentifier")
    return Page(html), identifier


def test_every_fmu_is_checked():
    names = {f.name for f in FMUS}
    assert {"aerobot.fmu", "environment.fmu", "controller.fmu", "aerobot-coupled.fmu"} <= names, names


@pytest.mark.parametrize("fmu", FMUS, ids=lambda f: f.name)
def test_every_link_is_in_the_page_or_on_the_web(fmu):
    p, _ = page(fmu)
    assert p.hrefs, "no links at all"
    for href in p.hrefs:
        assert "docs/" not in href and "src/" not in href, href
        if href.startswith("#"):
            assert href[1:] in p.ids, f"{fmu.name}: {href} has no target in the page"
        else:
            assert href.startswith(("http://", "https://")), f"{fmu.name}: {href} leaves the page"


def closed_loop_connections():
    with zipfile.ZipFile(SSP_DIR / "nevada-closed-loop.ssp") as z:
        root = ET.fromstring(z.read("SystemStructure.ssd"))
    return {(f"{k.get('startElement')}.{k.get('startConnector')}", f"{k.get('endElement')}.{k.get('endConnector')}")
            for k in root.iterfind("ssd:System/ssd:Connections/ssd:Connection", NS)}


@pytest.mark.parametrize("fmu", FMUS, ids=lambda f: f.name)
def test_the_coupling_recipe_is_the_systems(fmu):
    p, identifier = page(fmu)
    assert "coupling" in p.ids
    want = {c for c in closed_loop_connections() if identifier in (c[0].split(".")[0], c[1].split(".")[0])}
    assert want, identifier
    assert set(p.rows) == want
