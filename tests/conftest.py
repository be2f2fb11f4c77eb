import os

import pytest

os.environ.setdefault("MPLBACKEND", "Agg")


@pytest.fixture
def paper():
    from vibro_design import paper_design

    return paper_design()
