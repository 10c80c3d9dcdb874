"""A versioned JSON result read before any run wrote it gives its default, never an error."""

from kedro.io import DataCatalog, Version

from onroad.datasets.optional import DefaultedJSONDataset

DEFAULT = {"calibration_status": "not_estimated", "applied": False, "note": "none yet"}


def test_no_version_gives_the_default_and_a_saved_version_is_read_back(tmp_path):
    path = tmp_path / "03_primary" / "power_calibration.json"
    ds = DefaultedJSONDataset(filepath=str(path), version=Version(None, None), default=DEFAULT)
    first = ds.load()
    assert first == DEFAULT
    first["applied"] = True  # the caller's copy, not the dataset's default
    assert ds.load() == DEFAULT
    record = {"calibration_status": "estimated", "applied": True, "power_scale": 0.98}
    ds.save(record)
    assert DefaultedJSONDataset(filepath=str(path), version=Version(None, None), default=DEFAULT).load() == record
    assert len(list(path.iterdir())) == 1  # one timestamped version, nothing overwritten


def test_the_catalog_entry_of_the_project_builds_it(tmp_path):
    catalog = DataCatalog.from_config({"power_calibration": {
        "type": "onroad.datasets.optional.DefaultedJSONDataset",
        "filepath": str(tmp_path / "p.json"), "versioned": True, "default": DEFAULT}})
    assert catalog.load("power_calibration") == DEFAULT
