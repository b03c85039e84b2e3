"""Finding and starting headless Chromium for MiniWoB++: the extra's imports, the binaries, the driver.

The binaries are looked up on PATH (``chromium``, ``chromedriver``, as Debian's ``chromium`` and
``chromium-driver`` packages install them) unless ``ALPHA_TRACE_CHROMIUM`` / ``ALPHA_TRACE_CHROMEDRIVER``
name them. Selenium is always given both paths, so it never tries to download a driver.
"""

from __future__ import annotations

import importlib
import os
import shutil
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

from alpha_trace.envs.miniwob.errors import BrowserMissingError, ExtraMissingError
from alpha_trace.errors import EnvironmentFailure

__all__ = ["ENV_CHROMIUM", "ENV_CHROMEDRIVER", "CHROMIUM_ARGS", "BrowserPaths", "require_extra", "find_browser",
           "launch", "set_viewport", "browser_errors"]

ENV_CHROMIUM = "ALPHA_TRACE_CHROMIUM"
ENV_CHROMEDRIVER = "ALPHA_TRACE_CHROMEDRIVER"
_CHROMIUM_NAMES = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")
_DRIVER_NAMES = ("chromedriver",)
CHROMIUM_ARGS = (
    "--headless=new",
    "--no-sandbox",  # containers and CI run as root
    "--disable-gpu",
    "--disable-dev-shm-usage",
    "--force-device-scale-factor=1",  # one screenshot pixel is one CSS pixel: actions and a11y share coordinates
    "--force-color-profile=srgb",  # the same PNG bytes on every machine's display profile
    "--disable-smooth-scrolling",  # a wheel step lands at once, not over frames the screenshot might catch
    # A repaint redraws whole tiles, not only the changed rect into the tile already drawn: partial raster
    # anti-aliases edges (a button's rounded corners) one shade off a full raster, so the pixels would
    # depend on which frames happened to be painted on the way (a click's pressed frame, under load).
    "--disable-partial-raster",
    "--disable-extensions",
    "--no-first-run",
    "--mute-audio",
)


@dataclass(frozen=True, slots=True, kw_only=True)
class BrowserPaths:
    chromium: str
    chromedriver: str


def require_extra() -> None:
    """Import the `miniwob` extra's packages, or raise ExtraMissingError with the install line."""
    for module in ("selenium.webdriver", "miniwob"):
        try:
            importlib.import_module(module)
        except ImportError:
            raise ExtraMissingError(module.split(".")[0]) from None


def _executable(path: str) -> bool:
    return os.path.isfile(path) and os.access(path, os.X_OK)


def _locate(what: str, variable: str, names: tuple[str, ...]) -> str:
    explicit = os.environ.get(variable, "").strip()
    if explicit:
        if _executable(explicit):
            return explicit
        raise BrowserMissingError(what, f"${variable}={explicit} is not an executable file")
    for name in names:
        found = shutil.which(name)
        if found:
            return found
    raise BrowserMissingError(what, f"no {' or '.join(names[:2])} on PATH, and ${variable} is not set")


def find_browser() -> BrowserPaths:
    """The Chromium and chromedriver executables, or BrowserMissingError with the apt line."""
    return BrowserPaths(chromium=_locate("Chromium", ENV_CHROMIUM, _CHROMIUM_NAMES),
                        chromedriver=_locate("chromedriver", ENV_CHROMEDRIVER, _DRIVER_NAMES))


def launch(paths: BrowserPaths, width: int, height: int) -> Any:
    """A headless Chromium under Selenium with a viewport of exactly width x height CSS pixels."""
    require_extra()
    from selenium import webdriver
    from selenium.common.exceptions import WebDriverException
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    options.binary_location = paths.chromium
    for arg in CHROMIUM_ARGS:
        options.add_argument(arg)
    options.add_argument(f"--window-size={width},{height}")
    try:
        driver = webdriver.Chrome(service=Service(executable_path=paths.chromedriver), options=options)
    except WebDriverException as exc:
        raise EnvironmentFailure(f"could not start Chromium ({paths.chromium}) through {paths.chromedriver}: "
                                 f"{_first_line(exc)}") from None
    set_viewport(driver, width, height)
    return driver


def _first_line(exc: BaseException) -> str:
    text = (getattr(exc, "msg", None) or str(exc)).strip()
    return text.splitlines()[0] if text else type(exc).__name__


@contextmanager
def browser_errors(doing: str) -> Iterator[None]:
    """Turn a WebDriver failure (a crashed or closed browser, a dead driver) into an EnvironmentFailure."""
    from selenium.common.exceptions import WebDriverException
    from urllib3.exceptions import HTTPError

    try:
        yield
    except (WebDriverException, HTTPError, ConnectionError) as exc:  # the last two: the driver is gone
        raise EnvironmentFailure(f"Chromium failed while {doing}: {_first_line(exc)}") from None


def set_viewport(driver: Any, width: int, height: int) -> None:
    """Fix the page's viewport (window.innerWidth x innerHeight) whatever the window around it."""
    driver.execute_cdp_cmd("Emulation.setDeviceMetricsOverride",
                           {"width": int(width), "height": int(height), "deviceScaleFactor": 1, "mobile": False})
