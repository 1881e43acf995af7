"""The content-addressed FMU cache (response.fmu_cache): a change of the builder's sources changes the key."""

from __future__ import annotations


def test_a_change_of_the_builder_changes_the_cache_key(atlas_models, tmp_path, monkeypatch):
    from response import fmu_cache

    model = atlas_models["rigid"]
    before = fmu_cache.model_key(model)
    edited = tmp_path / "builder.py"
    edited.write_text(fmu_cache.SOURCES[1].read_text() + "\n# a fix\n")
    monkeypatch.setattr(fmu_cache, "SOURCES", [*fmu_cache.SOURCES[:1], edited, *fmu_cache.SOURCES[2:]])
    assert fmu_cache.model_key(model) != before
