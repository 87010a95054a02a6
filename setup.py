"""Package list for setuptools: `noisefx` and every package under app/, plus the data folders
glsl/ and assets/ (and their subfolders) as `noisefx.glsl` and `noisefx.assets` (see
pyproject.toml's package-dir and package-data). A new effect's package or shader folder needs
no line anywhere here."""

from setuptools import find_namespace_packages, find_packages, setup


def _under(prefix: str, folder: str, finder) -> list[str]:
    return [prefix, *(f"{prefix}.{name}" for name in finder(folder))]


setup(packages=[*_under("noisefx", "app", find_packages),
                *_under("noisefx.glsl", "glsl", find_namespace_packages),
                *_under("noisefx.assets", "assets", find_namespace_packages)])
