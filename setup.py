"""Package list for setuptools: `noisefx` and every package under app/, plus the data folders
glsl/ and assets/ (and their subfolders) as `noisefx.glsl` and `noisefx.assets` (see
pyproject.toml's package-dir and package-data). A new effect's package or shader folder needs
no line anywhere here. ``assets/gallery`` (the README's images) is not installed: nothing
reads it at run time."""

from setuptools import find_namespace_packages, find_packages, setup


def _under(prefix: str, folder: str, finder, exclude: tuple[str, ...] = ()) -> list[str]:
    return [prefix, *(f"{prefix}.{name}" for name in finder(folder, exclude=exclude))]


setup(packages=[*_under("noisefx", "app", find_packages),
                *_under("noisefx.glsl", "glsl", find_namespace_packages),
                *_under("noisefx.assets", "assets", find_namespace_packages,
                        exclude=("gallery", "gallery.*"))])
