"""What pyproject.toml cannot say: the bundled data (``data/``, at the repository's fixed
top level) is installed as the package ``vantage_data``, read through
``importlib.resources`` (``gcs.defaults``), so a wheel carries its maps, procedures and
scenarios and no path is derived from a checkout; the guides and the examples are
installed under ``share/vantage/`` for users to find."""

from pathlib import Path

from setuptools import find_packages, setup

HERE = Path(__file__).parent


def shared(folder: str) -> tuple[str, list[str]]:
    return f"share/vantage/{folder}", sorted(
        str(p.relative_to(HERE)) for p in (HERE / folder).glob("*") if p.is_file()
    )


setup(
    packages=[*find_packages(include=["planning*", "perception*", "missions*", "gcs*"]), "vantage_data"],
    package_dir={"vantage_data": "data"},
    package_data={"": ["*.tcss", "*.toml"], "vantage_data": ["**/*"]},
    data_files=[
        shared("examples"),
        shared("docs"),
        ("share/vantage/docs/commands", shared("docs/commands")[1]),
    ],
)
