"""The include graph of the C++ library follows the stages' layers: no arrow points up, no
cycle, and the simulated world (sim/, the truth) is seen only by the cell's wiring, the
apps, the bindings and the tests."""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

# Lowest first. An area may include its own headers and those of lower layers only.
LAYERS = [
    "core",
    "model",
    "jacobian",
    "estimation",
    "sensor",
    "perception",
    "features",
    "controller",
    "robots",
    "safety",
    "log",
    "sim",
    "cell",
    "visp",
    "pcl",
]  # visp, pcl: the ViSP and PCL plugins, register their stages in the cell's registries
INCLUDE = re.compile(r'#include\s+"msm/(\w+)/')


def includes():
    for top in ("cpp/include/msm", "cpp/src"):
        for f in (ROOT / top).rglob("*.[ch]pp"):
            area = f.relative_to(ROOT / top).parts[0]
            for dep in INCLUDE.findall(f.read_text()):
                yield f.relative_to(ROOT), area, dep


def test_every_area_is_a_known_layer():
    areas = {p.name for p in (ROOT / "cpp/include/msm").iterdir()} | {p.name for p in (ROOT / "cpp/src").iterdir()}
    assert areas <= set(LAYERS), f"areas without a layer: {areas - set(LAYERS)}"


def test_no_include_points_up():
    up = [
        f"{f}: {area} includes {dep}"
        for f, area, dep in includes()
        if dep != area and LAYERS.index(dep) >= LAYERS.index(area)
    ]
    assert up == [], "\n".join(up)


def test_only_the_cell_the_apps_the_bindings_and_the_tests_see_the_simulated_world():
    leaks = [str(f) for f, area, dep in includes() if dep == "sim" and area not in ("sim", "cell")]
    assert leaks == []
    assert any(dep == "sim" for _, area, dep in includes() if area == "cell")


def test_no_file_reaches_into_another_folder_by_a_relative_include():
    """A header shared between stages is included by its msm/ path (a private one of a
    stage lives in that stage's detail/ folder), never by "../"."""
    relative = re.compile(r'#include\s+"\.\./')
    hits = [
        str(f.relative_to(ROOT))
        for top in ("cpp", "apps", "bench", "tests/cpp")
        for f in (ROOT / top).rglob("*.[ch]pp")
        if relative.search(f.read_text())
    ]
    assert hits == []


def test_no_stage_header_sees_the_simulated_world_transitively():
    """A stage's public header (the layers below sim/) reaches sim/ through no chain of
    includes: what a real cell links sees no truth."""
    header = re.compile(r'#include\s+"(msm/[\w/]+\.hpp)"')
    base = ROOT / "cpp/include"

    def closure(path, seen):
        for inc in header.findall((base / path).read_text()):
            if inc not in seen and (base / inc).exists():
                seen.add(inc)
                closure(inc, seen)
        return seen

    stages = LAYERS[: LAYERS.index("sim")]
    leaks = [
        f"{h.relative_to(base)} sees {inc}"
        for h in (base / "msm").rglob("*.hpp")
        if h.relative_to(base).parts[1] in stages
        for inc in sorted(closure(str(h.relative_to(base)), set()))
        if inc.startswith("msm/sim/")
    ]
    assert leaks == [], "\n".join(leaks)
    assert closure("msm/cell/config.hpp", set()) & {"msm/sim/world.hpp"}  # the check sees through chains
