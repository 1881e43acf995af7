"""The command line's argparse parser class: light, so that ``--help`` and ``--version`` load nothing of
the physics."""

from __future__ import annotations

import argparse
import re

#: A value that starts with a minus sign and a digit is a value, not an option ("-20degC", "-1e-3").
NEGATIVE_VALUE = re.compile(r"^-(\d|\.\d)")


class Parser(argparse.ArgumentParser):
    """argparse with negative values that carry units ("--temperature -20degC") read as values."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = NEGATIVE_VALUE  # argparse's hook for values that look like options
