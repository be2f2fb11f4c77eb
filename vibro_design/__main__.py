"""``python -m vibro_design`` is ``vibro-design``."""

from .cli import main

main()
