"""A reduced soak (benchmarks/soak.py): memory and GL objects stay flat over
frames of a changing scene and over renderers created and closed."""

from __future__ import annotations

import importlib.util

from .conftest import REPO

spec = importlib.util.spec_from_file_location("soak", REPO / "benchmarks" / "soak.py")
soak = importlib.util.module_from_spec(spec)
spec.loader.exec_module(soak)

#: RSS may move by allocator noise and llvmpipe's code cache: a leak of one
#: texture (32x32) or one framebuffer (96x64) a frame would pass this in 10 KB
#: steps, so the bound is on the GL objects (exact) and a coarse RSS bound
RSS_GROWTH_MB = 40


def test_soak_is_flat():
    rows = soak.soak(frames=400, every=100, n_textures=120, log=lambda row: None)
    warm, last = rows[1], rows[-1]  # after frame 100 every kind of object has been seen
    from gloam.renderer import MAX_TARGETS, MAX_TEXTURES

    assert last["textures"] <= MAX_TEXTURES + 12  # the current scene's own may exceed the cap
    assert last["targets"] <= 2 * MAX_TARGETS
    assert last["programs"] <= warm["programs"] + 4  # a new variant now and then, not per frame
    assert last["mesh_parts"] <= warm["mesh_parts"]
    assert last["rss_mb"] - warm["rss_mb"] < RSS_GROWTH_MB, rows


def test_renderers_created_and_closed_do_not_grow():
    first, last = soak.churn(30, log=lambda row: None)
    assert last - first < RSS_GROWTH_MB
