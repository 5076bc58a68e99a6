"""``read_xosc`` on the published NCAP files and on variations it has never seen (issue 19 item 1).

The synthetic files are written by the tests: renamed parameters and entities, other
distributions, inline entities and trajectories, catalog maneuvers, a default namespace, and the
constructs that must be refused in one line.
"""

from __future__ import annotations

import dataclasses
import re
import shutil
from pathlib import Path

import pytest

from gaitdata import GaitModel
from gaitdata.errors import OptionalDependencyError, ScenarioFileError
from gaitdata.openscenario import plan_xosc_run, read_xosc, xmlsafe, xosc_preset

pytestmark = pytest.mark.filterwarnings("ignore::gaitdata.errors.ExtrapolationWarning")
REPO = Path(__file__).resolve().parents[3]
NCAP = REPO.parent / "shared" / "data" / "openscenario-ncap" / "OpenSCENARIO" / "NCAP"
SHARED = sorted(p for p in NCAP.rglob("*.xosc") if "Catalogs" not in p.parts)


@pytest.fixture(scope="module")
def model():
    return GaitModel.load()


def test_every_shared_file_is_there():
    """The shared NCAP files are where the tests read them (a missing copy fails, it does not skip)."""
    assert len(SHARED) == 9, SHARED


@pytest.fixture(scope="module")
def planned_motions():
    """Plans of the shared files' runs by their motion: the run's preset without its name, notes and record.

    The 83 runs of the shared files are 10 motions (a variation's lighting or ego speed leaves the pedestrian's
    preset as it is but for those three): `plan_xosc_run` plans each motion once, for its first run, and a later
    run of the same motion is checked against that plan (planning all 83 took 5.5 CPU-s; each repeated plan gave
    the same speeds, array for array).
    """
    return {}


def _plan_of_motion(plans: dict, model, run):
    motion = repr(dataclasses.replace(xosc_preset(run, model), name="", notes=(), record={}))
    if motion not in plans:
        plans[motion] = plan_xosc_run(model, run, rate_hz=50.0)
    return plans[motion]


@pytest.mark.parametrize("path", SHARED, ids=lambda p: str(p.relative_to(NCAP)))
def test_every_shared_file_is_read_and_every_run_planned(path, model, planned_motions):
    """Every shared file gives its runs (CBLA, a bicyclist base, names its entities instead), each planned."""
    if path.name == "CBLA.xosc":
        with pytest.raises(ScenarioFileError, match=r"no pedestrian entity .*Target \(Vehicle NCAP_Bicycle\)"):
            read_xosc(path)
        return
    runs = read_xosc(path)
    assert runs and all(r.height_m in (1.8, 1.154) and r.speed_mps > 0 for r in runs)
    for run in runs:
        assert run.reach_distance_m > 0
        planned = _plan_of_motion(planned_motions, model, run)
        speed = planned.trajectory.speed_mps
        assert speed.max() == pytest.approx(run.speed_mps, abs=1e-9) and speed[0] == 0 and speed[-1] == 0


def test_variation_expands_the_cartesian_product():
    """CPNA's standard range: 6 ego speeds x 3 impact locations x 2 lightings = 36 runs, in document order."""
    runs = read_xosc(NCAP / "CA-FC_2026" / "Variations" / "StandardRange" / "CPNA.xosc")
    assert len(runs) == 36 and runs[0].scenario.name == "CPNA.xosc"
    assert [r.assigned["Ego_speed_kph"] for r in runs[::6]] == ["10.0", "20.0", "30.0", "40.0", "50.0", "60.0"]
    assert [r.assigned["ImpactLocation"] for r in runs[:6:2]] == ["25", "50", "75"]
    assert [r.assigned["LightingConditions"] for r in runs[:2]] == ["Sunny", "Night"]


def test_cpna_numbers_follow_the_files_expressions():
    """CPNA at 50 %: the speed is reached at target s - steady distance = (4 + 0 - (0.6/2 - 0.36)) - (4 - 1) m."""
    run = read_xosc(NCAP / "CA-FC_2026" / "Variations" / "StandardRange" / "CPNA.xosc")[2]
    assert run.assigned["ImpactLocation"] == "50"
    assert run.sync_distance_m == pytest.approx(4 + 0 - (0.6 / 2 - 0.36), abs=1e-12)
    assert run.steady_distance_m == pytest.approx(3.0) and run.reach_distance_m == pytest.approx(1.06, abs=1e-12)
    assert run.path_length_m == pytest.approx(8.0) and run.speed_kmh == pytest.approx(5.0)
    assert run.protocol_id == "CPNA" and run.target == "NCAP_Adult"


def test_longitudinal_speed_action_distance():
    """CPLA (base CBLA with the pedestrian assigned): linear over 2 Q / v seconds covers Q = 1 m."""
    runs = read_xosc(NCAP / "CA-FC_2026" / "Variations" / "StandardRange" / "CPLA_FCW.xosc")
    assert len(runs) == 4 * 2 and {r.target for r in runs} == {"NCAP_Adult"}
    assert all(r.reach_distance_m == pytest.approx(1.0) and r.path_length_m is None for r in runs)


def test_child_is_planned_as_a_child(model):
    """A 1.154 m target is within the model's child statures: planned as a child, at its catalog height."""
    run = read_xosc(NCAP / "CA-FC_2026" / "CPNCO.xosc")[0]
    preset = xosc_preset(run, model)
    assert preset.target_class == "child" and preset.height_m == 1.154
    assert any("bounding-box height" in n for n in preset.notes)


# --- files it has never seen -------------------------------------------------------------------------------


def _copy_catalogs(tmp_path: Path) -> Path:
    shutil.copytree(NCAP / "Catalogs", tmp_path / "Catalogs")
    (tmp_path / "Scenarios" / "Variations").mkdir(parents=True)
    return tmp_path / "Scenarios"


def _renamed(text: str, names: list[str], *, variation: bool) -> str:
    mapping = {name: f"q{k:02d}Zz" for k, name in enumerate(sorted(names, key=len, reverse=True))}
    for name, new in mapping.items():
        text = re.sub(rf'(ParameterDeclaration name=")({re.escape(name)})"', rf'\g<1>{new}"', text)
        text = re.sub(rf"\${re.escape(name)}(?![A-Za-z0-9_])", f"${new}", text)
        if variation:
            text = re.sub(rf'(parameterName|parameterRef)="{re.escape(name)}"', rf'\1="{new}"', text)
    return text.replace('"VRU"', '"Fussgaenger"')


def test_renamed_parameters_and_entities_give_the_same_runs(tmp_path):
    """Other years name their parameters otherwise: with every name changed, the runs read are the same."""
    base_text = (NCAP / "CA-FC_2026" / "CPNA.xosc").read_text(encoding="utf-8")
    names = re.findall(r'ParameterDeclaration name="([^"]+)"', base_text)
    variation_text = (NCAP / "CA-FC_2026" / "Variations" / "StandardRange" / "CPFA.xosc").read_text(encoding="utf-8")
    folder = _copy_catalogs(tmp_path)
    (folder / "Base.xosc").write_text(_renamed(base_text, names, variation=False), encoding="utf-8")
    variation = _renamed(variation_text, names, variation=True).replace("../../CPNA.xosc", "../Base.xosc")
    (folder / "Variations" / "Var.xosc").write_text(variation, encoding="utf-8")
    assert "VRU_accelerationDist" not in (folder / "Base.xosc").read_text()
    original = read_xosc(NCAP / "CA-FC_2026" / "Variations" / "StandardRange" / "CPFA.xosc")
    renamed = read_xosc(folder / "Variations" / "Var.xosc")
    fields = ("speed_mps", "reach_distance_m", "steady_distance_m", "sync_distance_m", "path_length_m", "height_m")
    assert [[getattr(r, f) for f in fields] for r in renamed] == [[getattr(r, f) for f in fields] for r in original]
    assert renamed[0].entity == "Fussgaenger" and renamed[0].protocol_id is None


SYNTHETIC = """<?xml version="1.0" encoding="utf-8"?>
<OpenSCENARIO xmlns="http://example.org/not-the-schema">
  <FileHeader revMajor="1" revMinor="2" date="2025-01-01T00:00:00" author="test" description="synthetic walk"/>
  <ParameterDeclarations>
    <ParameterDeclaration name="walkKph" parameterType="double" value="4"/>
    <ParameterDeclaration name="startGap" parameterType="double" value="${{1.2*2}}"/>
    <ParameterDeclaration name="tallness" parameterType="double" value="1.2"/>
  </ParameterDeclarations>
  <CatalogLocations><ManeuverCatalog><Directory path="cats"/></ManeuverCatalog></CatalogLocations>
  <RoadNetwork/>
  <Entities>
    <ScenarioObject name="car"><Vehicle name="car" vehicleCategory="car"/></ScenarioObject>
    <ScenarioObject name="kid">
      <Pedestrian name="kid1" pedestrianCategory="pedestrian" mass="20" model="m">
        <BoundingBox><Center x="0" y="0" z="0.6"/>
          <Dimensions height="$tallness" length="0.3" width="0.4"/></BoundingBox>
      </Pedestrian>
    </ScenarioObject>
  </Entities>
  <Storyboard>
    <Init><Actions>
      <Private entityRef="kid"><PrivateAction><RoutingAction><FollowTrajectoryAction>
        <TrajectoryRef><Trajectory name="line" closed="false"><Shape><Polyline>
          <Vertex><Position><WorldPosition x="0" y="0"/></Position></Vertex>
          <Vertex><Position><WorldPosition x="3" y="4"/></Position></Vertex>
          <Vertex><Position><WorldPosition x="3" y="10"/></Position></Vertex>
        </Polyline></Shape></Trajectory></TrajectoryRef>
        <TimeReference><None/></TimeReference><TrajectoryFollowingMode followingMode="position"/>
      </FollowTrajectoryAction></RoutingAction></PrivateAction></Private>
    </Actions></Init>
    <Story name="s"><Act name="warmup"/><Act name="a"><ManeuverGroup name="g" maximumExecutionCount="1">
      <Actors selectTriggeringEntities="false"><EntityRef entityRef="kid"/></Actors>
      {maneuver}
    </ManeuverGroup></Act></Story>
  </Storyboard>
</OpenSCENARIO>
"""
CATALOG_MANEUVER = """<CatalogReference catalogName="moves" entryName="walkOff"><ParameterAssignments>
        <ParameterAssignment parameterRef="v" value="${$walkKph/3.6}"/>
        <ParameterAssignment parameterRef="d" value="$startGap"/></ParameterAssignments></CatalogReference>"""
MOVES = """<?xml version="1.0"?>
<OpenSCENARIO><FileHeader revMajor="1" revMinor="2" description="moves"/><Catalog name="moves">
  <Maneuver name="walkOff">
    <ParameterDeclarations><ParameterDeclaration name="v" parameterType="double" value="1"/>
      <ParameterDeclaration name="d" parameterType="double" value="1"/></ParameterDeclarations>
    <Event name="e" priority="override"><Action name="go"><PrivateAction>
      <LongitudinalAction>{speed}</LongitudinalAction></PrivateAction></Action></Event>
  </Maneuver></Catalog></OpenSCENARIO>
"""
SPEED_ACTION = """<SpeedAction><SpeedActionDynamics dynamicsShape="cubic" dynamicsDimension="distance" value="$d"/>
      <SpeedActionTarget><AbsoluteTargetSpeed value="$v"/></SpeedActionTarget></SpeedAction>"""


def _synthetic(tmp_path: Path, *, maneuver: str = CATALOG_MANEUVER, speed: str = SPEED_ACTION) -> Path:
    (tmp_path / "cats").mkdir(exist_ok=True)
    (tmp_path / "cats" / "moves.xosc").write_text(MOVES.replace("{speed}", speed), encoding="utf-8")
    path = tmp_path / "walk.xosc"
    path.write_text(SYNTHETIC.replace("{maneuver}", maneuver).replace("{{", "{").replace("}}", "}"), encoding="utf-8")
    return path


def test_other_nesting_inline_entity_trajectory_and_catalog_maneuver(tmp_path, model):
    """An inline pedestrian, an inline world-coordinate path, a catalog maneuver and a default namespace."""
    [run] = read_xosc(_synthetic(tmp_path))
    assert (run.entity, run.target, run.height_m) == ("kid", "kid1", 1.2)
    assert run.speed_mps == pytest.approx(4 / 3.6) and run.reach_distance_m == pytest.approx(2.4)
    assert run.path_length_m == pytest.approx(5.0 + 6.0)
    planned = plan_xosc_run(model, run, rate_hz=100.0)
    travelled = float(planned.trajectory.speed_mps.sum() / 100.0)
    assert travelled == pytest.approx(11.0, abs=0.02)  # start, steady and stop end at the end of the 11 m path


@pytest.mark.parametrize("dimension, value, reach", [("time", "3", 4 / 3.6 * 3 / 2), ("rate", "0.5", (4 / 3.6) ** 2),
                                                      ("distance", "1.7", 1.7)])
def test_speed_action_dimensions(tmp_path, dimension, value, reach):
    """A SpeedAction from standing reaches v over d, v T / 2 or v^2 / (2 a)."""
    speed = SPEED_ACTION.replace('dynamicsDimension="distance" value="$d"',
                                 f'dynamicsDimension="{dimension}" value="{value}"')
    [run] = read_xosc(_synthetic(tmp_path, speed=speed))
    assert run.reach_distance_m == pytest.approx(reach)


def test_stationary_pedestrian(tmp_path, model):
    """A pedestrian no action moves stands: speed 0, planned standing with every joint at 0."""
    [run] = read_xosc(_synthetic(tmp_path, maneuver=""))
    assert run.speed_mps == 0 and run.reach_distance_m is None
    planned = plan_xosc_run(model, run, rate_hz=50.0)
    assert planned.preset.layout == "stationary"
    assert all((planned.trajectory[f"{j}_deg"] == 0).all() for j in ("hip_left", "knee_right", "shoulder_left"))


def test_variation_with_a_range_and_value_sets(tmp_path):
    """A DistributionRange x a ValueSetDistribution: 5 speeds x 2 gaps = 10 runs, the first factor slowest."""
    _synthetic(tmp_path)
    (tmp_path / "var.xosc").write_text("""<?xml version="1.0"?>
<OpenSCENARIO><FileHeader revMajor="1" revMinor="2" description="v"/><ParameterValueDistribution>
  <ScenarioFile filepath="walk.xosc"/><Deterministic>
    <DeterministicSingleParameterDistribution parameterName="walkKph">
      <DistributionRange stepWidth="0.5"><Range lowerLimit="3" upperLimit="5"/></DistributionRange>
    </DeterministicSingleParameterDistribution>
    <DeterministicMultiParameterDistribution><ValueSetDistribution>
      <ParameterValueSet><ParameterAssignment parameterRef="startGap" value="1"/></ParameterValueSet>
      <ParameterValueSet><ParameterAssignment parameterRef="startGap" value="2"/></ParameterValueSet>
    </ValueSetDistribution></DeterministicMultiParameterDistribution>
  </Deterministic></ParameterValueDistribution></OpenSCENARIO>""", encoding="utf-8")
    runs = read_xosc(tmp_path / "var.xosc")
    assert [round(r.speed_kmh, 9) for r in runs] == [3, 3, 3.5, 3.5, 4, 4, 4.5, 4.5, 5, 5]
    assert [r.reach_distance_m for r in runs[:2]] == [1.0, 2.0] and runs[9].name == "var#10"


@pytest.mark.parametrize("speed, element", [
    ("<SpeedProfileAction/>", "SpeedProfileAction"),
    ("<LongitudinalDistanceAction/>", "LongitudinalDistanceAction"),
    ('<SpeedAction><SpeedActionDynamics dynamicsShape="linear" dynamicsDimension="time" value="1"/>'
     '<SpeedActionTarget><RelativeTargetSpeed entityRef="car" value="1"/></SpeedActionTarget></SpeedAction>',
     "RelativeTargetSpeed"),
    ('<SpeedAction><SpeedActionDynamics dynamicsShape="wobbly" dynamicsDimension="time" value="1"/>'
     '<SpeedActionTarget><AbsoluteTargetSpeed value="1"/></SpeedActionTarget></SpeedAction>', "wobbly"),
])
def test_unknown_constructs_are_named(tmp_path, speed, element):
    """A construct that decides the speed and is not handled gets one line naming it."""
    with pytest.raises(ScenarioFileError) as error:
        read_xosc(_synthetic(tmp_path, speed=speed))
    assert element in str(error.value) and "\n" not in str(error.value)


@pytest.mark.parametrize("body, element", [
    ("<Stochastic/>", "Stochastic"),
    ("<Deterministic><DeterministicSingleParameterDistribution parameterName=\"walkKph\"><UserDefinedDistribution "
     "type=\"x\">1</UserDefinedDistribution></DeterministicSingleParameterDistribution></Deterministic>",
     "UserDefinedDistribution"),
    ("<Deterministic><DeterministicSingleParameterDistribution parameterName=\"nosuch\"><DistributionSet>"
     "<Element value=\"1\"/></DistributionSet></DeterministicSingleParameterDistribution></Deterministic>", "nosuch"),
])
def test_distributions_not_handled_are_named(tmp_path, body, element):
    """Stochastic and user-defined distributions, or an undeclared parameter, are refused by name."""
    _synthetic(tmp_path)
    (tmp_path / "var.xosc").write_text(f'<OpenSCENARIO><FileHeader revMajor="1"/><ParameterValueDistribution>'
                                       f'<ScenarioFile filepath="walk.xosc"/>{body}</ParameterValueDistribution>'
                                       "</OpenSCENARIO>", encoding="utf-8")
    with pytest.raises(ScenarioFileError, match=element):
        read_xosc(tmp_path / "var.xosc")


@pytest.mark.parametrize("text, words", [
    ('<?xml version="1.0"?><!DOCTYPE lolz [<!ENTITY lol "lol"><!ENTITY lol2 "&lol;&lol;&lol;">]>'
     "<OpenSCENARIO>&lol2;</OpenSCENARIO>", "refused"),
    ('<?xml version="1.0"?><!DOCTYPE x [<!ENTITY e SYSTEM "file:///etc/passwd">]><OpenSCENARIO>&e;</OpenSCENARIO>',
     "refused"),
    ('<?xml version="1.0"?><!DOCTYPE OpenSCENARIO SYSTEM "http://127.0.0.1:9/x.dtd"><OpenSCENARIO/>', "refused"),
    ("<OpenSCENARIO>" + "<a>" * 80 + "</a>" * 80 + "</OpenSCENARIO>", "nested deeper"),
    ("<OpenSCENARIO><unclosed></OpenSCENARIO>", "not well-formed"),
    ('<OpenSCENARIO><FileHeader revMajor="2"/></OpenSCENARIO>', "only OpenSCENARIO XML 1.x"),
    ("<Catalog/>", "not <OpenSCENARIO>"),
])
def test_hardened_parsing(tmp_path, text, words):
    """No DTD, entity or external reference is expanded or fetched; depth is capped; bad XML is one line."""
    path = tmp_path / "bad.xosc"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(ScenarioFileError, match=words):
        read_xosc(path)


def test_size_cap(tmp_path, monkeypatch):
    """A file over the size cap is refused before it is parsed."""
    path = _synthetic(tmp_path)
    monkeypatch.setattr(xmlsafe, "MAX_FILE_BYTES", 100)
    with pytest.raises(ScenarioFileError, match="more than the 100 read"):
        read_xosc(path)


def test_missing_defusedxml_says_what_to_install(tmp_path, monkeypatch):
    """Without the ``xosc`` extra the reader says in one line what to install."""
    import importlib

    real = importlib.import_module

    def fake(name, *args):
        if name.startswith("defusedxml"):
            raise ImportError(name)
        return real(name, *args)

    monkeypatch.setattr("gaitdata._optional.importlib.import_module", fake)
    with pytest.raises(OptionalDependencyError, match=r"pip install 'gaitdata\[xosc\]'"):
        read_xosc(_synthetic(tmp_path))
