"""A user's own mesh: a gmsh ``.geo`` script or ``.msh`` file, its groups read by name.

A ``.geo`` file is run by gmsh's own parser (``gmsh.merge``) and meshed in 2D unless the
script meshes it itself; a ``.msh`` file is read as it is. The physical groups are the
scene's names: the surfaces are the fluid cells, the curves the boundaries
(``regions.boundaries`` keys and ``regions.coupled``), as with the builders of this
package. Every physical group must have a name, and there must be a physical surface.

A scene refers to the file with :meth:`hybrid.scene.MeshSpec.file`, which records the
file's SHA-256 so that the scene's hash (and a cached result) changes with the file's
content; a file changed since then is refused.

Parameters (``params``)
-----------------------
path : the ``.geo`` or ``.msh`` file (absolute, or relative to the working directory).
sha256 : the content digest the scene was made with (None: not checked).
"""

from __future__ import annotations

import hashlib
from pathlib import Path
from typing import Any, Mapping

from hybrid.errors import ConfigError
from meshes import _params as p

NAME = "file"
DEFAULTS: dict[str, Any] = {"path": None, "sha256": None}
SUFFIXES = (".geo", ".msh")
FIELD = "regions.mesh.params['path']"


def digest(path: Path | str) -> str:
    """SHA-256 of the file's bytes (hex)."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def mesh_file(params: Mapping[str, Any]) -> Path:
    """The file of ``params`` after the checks that need no gmsh: a ``.geo`` or ``.msh``
    path that exists, is a readable file and (if ``sha256`` is given) has that content."""
    q = p.resolve(NAME, params, DEFAULTS)
    raw = q["path"]
    if not isinstance(raw, (str, Path)) or not str(raw):
        raise ConfigError(f"{FIELD} = {raw!r} is not allowed: the path of a .geo or .msh file")
    path = Path(raw)
    if path.suffix.lower() not in SUFFIXES:
        raise ConfigError(f"{FIELD} = {str(path)!r} is not allowed: a gmsh file ending in "
                          f"{' or '.join(SUFFIXES)}")
    if not path.is_file():
        raise ConfigError(f"{FIELD} = {str(path)!r}: no such mesh file")
    try:
        actual = digest(path)
    except OSError as exc:
        raise ConfigError(f"{FIELD} = {str(path)!r}: the mesh file cannot be read "
                          f"({exc.strerror})") from None
    if q["sha256"] is not None and actual != q["sha256"]:
        raise ConfigError(f"{FIELD} = {str(path)!r}: the mesh file has changed since the scene "
                          f"was made (SHA-256 {actual[:12]}…, scene {str(q['sha256'])[:12]}…); "
                          f"make the scene again")
    return path


def draw(model: Any, params: Mapping[str, Any]) -> dict[str, int]:
    """Read the file into ``model`` (geometry and, for ``.msh``, mesh); return its groups
    ``{name: tag}``. Unreadable files and unnamed groups are a :class:`ConfigError`."""
    import gmsh

    path = mesh_file(params)
    try:
        gmsh.merge(str(path))
    except Exception as exc:  # gmsh reports parse and read errors as Exception(text)
        raise ConfigError(f"{FIELD} = {str(path)!r}: gmsh cannot read it: {exc}") from None
    groups: dict[str, int] = {}
    surfaces = 0
    for dim, tag in model.getPhysicalGroups():
        name = model.getPhysicalName(dim, tag)
        if not name:
            raise ConfigError(f"{FIELD} = {str(path)!r}: physical group (dim {dim}, tag {tag}) "
                              f"has no name; name every group (Physical Curve(\"wall\") = ...)")
        groups[name] = tag
        surfaces += dim == 2
    if surfaces == 0:
        raise ConfigError(f"{FIELD} = {str(path)!r}: no physical surface; the fluid cells must "
                          f"be one (Physical Surface(\"fluid\") = ...)")
    return groups


def build(model: Any, params: Mapping[str, Any]) -> Any:
    """Read the file and, for a ``.geo`` script that does not mesh itself, mesh it in 2D."""
    draw(model, params)
    if len(model.mesh.getNodes()[0]) == 0:
        model.mesh.generate(2)
    return model
