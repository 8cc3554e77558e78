"""Every YAML example in docs/ loads, and is valid for its schema (arm, platform, catalog,
task, ranking weights)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from dynsim._io import load_yaml_text

DOCS = Path(__file__).resolve().parents[1] / "docs"
EXAMPLES = [(md.name, k, block) for md in sorted(DOCS.glob("*.md"))
            for k, block in enumerate(re.findall(r"```yaml\n(.*?)```",
                                                 md.read_text(encoding="utf-8"), re.S))]


def test_the_docs_have_examples():
    assert {name for name, _, _ in EXAMPLES} >= {"arm_spec.md", "platform_spec.md", "task.md"}


@pytest.mark.parametrize(("doc", "index", "text"), EXAMPLES,
                         ids=[f"{d}[{k}]" for d, k, _ in EXAMPLES])
def test_yaml_example_loads(doc, index, text, tmp_path, monkeypatch):
    from dynsim.catalog import CATALOG_ENV, catalog, read_catalog
    from dynsim.evaluation.ranking import load_weights
    from dynsim.specs.arm import parse_arm_spec
    from dynsim.specs.platform import parse_platform
    from dynsim.specs.task import load_task

    data = load_yaml_text(text)
    if "convention" in data:
        spec = parse_arm_spec(data, source=doc)
        assert spec.dof == len(data["joints"])
    elif "base_anchors_m" in data:
        platform = parse_platform(data, doc)
        assert platform.feasible(platform.home_pose)
    elif "robots" in data:  # a catalog; its arm specs are the arm spec example
        arm = next(b for _, _, b in EXAMPLES if "convention:" in b)
        for entry in data["robots"].values():
            if "spec" in entry:
                (tmp_path / entry["spec"]).parent.mkdir(parents=True, exist_ok=True)
                (tmp_path / entry["spec"]).write_text(arm)
        (tmp_path / "catalog.yaml").write_text(text)
        assert set(read_catalog(tmp_path / "catalog.yaml")) == set(data["robots"])
        if not set(data["robots"]) & set(catalog()):  # a user catalog: it joins the bundled
            monkeypatch.setenv(CATALOG_ENV, str(tmp_path / "catalog.yaml"))
            assert set(data["robots"]) <= set(catalog())
    elif "waypoints" in data:  # through the loader, from a file as a user writes it
        (tmp_path / "task.yaml").write_text(text)
        task = load_task(tmp_path / "task.yaml")
        assert len(task.waypoints) == len(data["waypoints"])
        task.check_bases(catalog())
    elif "weights" in data:
        (tmp_path / "weights.yaml").write_text(text)
        assert load_weights(tmp_path / "weights.yaml") == data["weights"]
    else:
        pytest.fail(f"{doc}: YAML example {index} is of no known schema")
