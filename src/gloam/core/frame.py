"""One frame: a scene seen by a camera at a size, and the API the features use.

The renderer makes a :class:`Frame` per rendered image (and per nested view: a
capture's faces, the AOVs a ray-traced shadow starts from) and runs its passes.
Features reach the GPU only through it:

- :meth:`program` / :meth:`mesh_program`: programs composed with the frame's
  (and a batch's) defines and plugs;
- :meth:`draw_batches`: draw prepared batches with a program and a
  :class:`~gloam.core.state.PassState` (shadow buffers, the fog's distance pass);
- :meth:`fullscreen`: a screen pass;
- :meth:`subview`: the scene rendered from another camera (environment captures);
- :meth:`aovs`: float buffers of this frame's view (ray-traced shadows).
"""

from __future__ import annotations

import numpy as np

from .. import camera as cam
from ..colors import srgb_to_linear
from ..shaderlib import Plug
from .state import PassState

#: the material textures sampled with anisotropic filtering (render.anisotropy)
FILTERED_MAPS = ("u_diffuse_map", "u_normal_map")

MESH_VERTEX = "core/mesh.vert"


def mat4(m: np.ndarray) -> bytes:
    """A 4x4 (or 3x3) matrix for column vectors as GL wants it (column-major)."""
    return np.ascontiguousarray(m.T, dtype="f4").tobytes()


def set_uniform(prog, name: str, value) -> None:
    """Set a uniform if the program has it: bytes are written as they are, a
    numpy matrix is for column vectors (transposed for GL)."""
    u = prog.get(name, None)
    if u is None:
        return
    if isinstance(value, np.ndarray):
        value = np.ascontiguousarray(value.T, dtype="f4").tobytes()
    if isinstance(value, bytes):
        # a compiler may trim an array's unused trailing elements: write what is active
        u.write(value[: u.array_length * 4 * u.dimension])
    else:
        u.value = value


class Frame:
    def __init__(
        self,
        renderer,
        scene,
        camera,
        width: int,
        height: int,
        samples: int = 1,
        *,
        shading: str = "blinn-phong",
        depth: int = 0,
        exclude: frozenset[int] = frozenset(),
        purpose: str = "image",
        aov_names: tuple[str, ...] = (),
    ) -> None:
        self.renderer = renderer
        self.ctx = renderer.ctx
        self.scene = scene
        self.camera = camera
        self.width, self.height, self.samples = width, height, samples
        self.shading = shading
        #: 0 for the image asked for; 1 for a view nested in it (a capture)
        self.depth = depth
        #: object indices this view leaves out (a mirror capturing its surroundings)
        self.exclude = exclude
        #: "image" (a rendered frame) or "aovs" (float buffers: ``aov_names``)
        self.purpose = purpose
        self.aov_names = aov_names
        self.view = cam.view_matrix(camera)
        self.proj = cam.projection_matrix(camera, width / height)
        self.table = renderer.table  # synced by the renderer for this scene
        self.features = [] if shading == "bare" else renderer.active_features(scene)
        #: what features keep for this frame, by feature name
        self.data: dict[str, object] = {}
        self.units = renderer.units
        #: the sky is exactly the clear colour (a feature says so: flat fog): no sky pass
        self.flat_sky = False
        #: linear clear colour of the camera pass (a feature may change it: fog)
        self.clear_color = tuple(float(c) for c in srgb_to_linear(scene.render.background))
        self.uniforms: dict[str, object] = {
            "u_view": mat4(self.view),
            "u_proj": mat4(self.proj),
            "u_eye": tuple(map(float, camera.position)),
            "u_ortho": camera.type == "orthographic",
            "u_view_dir": tuple(map(float, cam.forward(camera))),
            "u_inv_view_proj": mat4(np.linalg.inv(self.proj @ self.view)),
            "u_near": float(camera.near),
            "u_background": self.clear_color,
        }
        self._contributions: dict[str, tuple[dict, tuple[Plug, ...]]] = {}
        self._pass_keys: dict[str, tuple] = {}
        self._bound: set[tuple[str, int]] = set()

    # --- features' contributions ------------------------------------------------------

    def contributions(self, pass_name: str) -> tuple[dict, tuple[Plug, ...]]:
        """(defines, plugs) every feature adds to ``pass_name``'s programs."""
        got = self._contributions.get(pass_name)
        if got is None:
            defines: dict[str, object] = {}
            plugs: list[Plug] = []
            self.plugs = plugs  # what features before this one plugged (read by later ones)
            for f in self.features:
                c = f.contribute(self, pass_name)
                if c is not None:
                    defines.update(c.defines)
                    plugs.extend(c.plugs)
            got = self._contributions[pass_name] = (defines, tuple(plugs))
        return got

    def program(self, vertex: str, fragment: str, pass_name: str | None = None,
                defines=None, plugs=()):  # fmt: skip
        """A program; with ``pass_name``, the features' defines and plugs of that
        pass are added (and their uniforms bound, once per frame)."""
        d: dict[str, object] = {}
        p: list[Plug] = []
        if pass_name is not None:
            fd, fp = self.contributions(pass_name)
            d.update(fd)
            p.extend(fp)
        d.update(defines or {})
        p.extend(plugs)
        prog = self.renderer.programs.get(vertex, fragment, d, _ordered(p))
        if pass_name is not None:
            self.bind(prog, pass_name)
        return prog

    def bind(self, prog, pass_name: str) -> None:
        """The frame's and the features' uniforms of ``prog``, once per frame."""
        key = (pass_name, prog.glo)
        if key in self._bound:
            return
        self._bound.add(key)
        for name, value in self.uniforms.items():
            set_uniform(prog, name, value)
        for f in self.features:
            f.bind(self, prog, pass_name)

    def mesh_program(self, pass_name: str, batch, fragment: str, extra_defines=None):
        """The program that draws ``batch`` in ``pass_name``: the frame's, the
        batch's and (for dynamic draws) this frame's per-draw contributions.
        Kept on the batch by (pass, fragment, the frame's contributions) when the
        batch has no per-frame contributions."""
        cacheable = not batch.dynamic
        if cacheable:
            key = (pass_name, fragment, self._pass_key(pass_name), _frozen(extra_defines))
            prog = batch.programs.get(key)
            if prog is not None:
                self.bind(prog, pass_name)
                return prog
        prog = self._mesh_program(pass_name, batch, fragment, extra_defines)
        if cacheable:
            batch.programs[key] = prog
        return prog

    def _pass_key(self, pass_name: str) -> tuple:
        got = self._pass_keys.get(pass_name)
        if got is None:
            d, p = self.contributions(pass_name)
            got = self._pass_keys[pass_name] = (tuple(sorted(d.items())), p)
        return got

    def _mesh_program(self, pass_name: str, batch, fragment: str, extra_defines=None):
        defines, plugs = batch.static_key(pass_name)
        d = dict(defines)
        p = list(plugs)
        for f in batch.dynamic:
            c = f.draw_frame(self, batch)
            if c is not None:
                d.update(c.defines)
                p.extend(c.plugs)
        d.update(extra_defines or {})
        return self.program(MESH_VERTEX, fragment, pass_name, d, p)

    # --- drawing ----------------------------------------------------------------------

    def draw_batches(self, prog, state: PassState, casters_only: bool = False,
                     per_object_culling: bool = False, program_for=None,
                     before_draw=None) -> int:  # fmt: skip
        """Draw the prepared batches (the excluded objects left out; ``casters_only``:
        the shadow casters) with ``prog`` (or ``program_for(batch)``) in ``state``.
        ``per_object_culling``: single-sided materials cull back faces (camera
        passes); otherwise the state's culling applies to all. Mirroring
        transforms flip the winding (front_face) either way. Batches without
        per-frame work go in multi-draw groups. Returns the number of draw calls."""
        ctx = self.ctx
        state.apply(ctx)
        cull_now, front_now = state.cull, state.front_face
        units = self.units
        table = self.table
        calls = 0
        for item in table.drawables(self.exclude, casters_only):
            b = item.first if hasattr(item, "commands") else item
            p = program_for(b) if program_for is not None else prog
            if p is None:
                continue
            for name, tex in b.textures.items():
                if name in p:
                    p[name].value = units.bind(tex, name)
                    if name in FILTERED_MAPS:  # render.anisotropy, as this frame's scene says
                        self.renderer.set_anisotropy(tex, self.scene.render.anisotropy)
            if before_draw is not None:
                before_draw(p, b)
            cull = ("none" if b.double_sided else "back") if per_object_culling else state.cull
            front = "cw" if b.mirrored else "ccw"
            if cull != cull_now:
                if cull == "none":
                    ctx.disable(ctx.CULL_FACE)
                else:
                    ctx.enable(ctx.CULL_FACE)
                    ctx.cull_face = cull
                cull_now = cull
            if front != front_now:
                ctx.front_face = front
                front_now = front
            table.draw(item, p)
            calls += 1
        ctx.front_face = "ccw"
        self.renderer.stats["draws"] += calls
        return calls

    def fullscreen(self, prog) -> None:
        """One triangle over the viewport (core/fullscreen.vert)."""
        self.renderer.fullscreen(prog)

    # --- nested views ---------------------------------------------------------------

    def subview(self, camera, width: int, height: int, exclude=(), samples: int = 1) -> np.ndarray:
        """The scene from ``camera`` as an (H, W, 3) uint8 sRGB image (row 0 at the
        top), rendered as a view nested in this frame: ``exclude`` leaves objects
        out, and features see ``depth > 0`` (no captures inside captures)."""
        return self.renderer.render_frame(
            self.scene, camera, width, height, samples, depth=self.depth + 1,
            exclude=frozenset(exclude) | self.exclude,
        )  # fmt: skip

    def aovs(self, names) -> dict[str, np.ndarray]:
        """Float buffers of this frame's view (see :meth:`Renderer.render_aovs`)."""
        return self.renderer.render_aovs(
            self.scene, names, self.camera, width=self.width, height=self.height
        )


def _frozen(d) -> tuple:
    return tuple(sorted(d.items())) if d else ()


def _ordered(plugs: list[Plug]) -> tuple[Plug, ...]:
    """Plugs in their features' order, each once."""
    return tuple(sorted(dict.fromkeys(plugs), key=lambda p: p.order))
