import atexit
import os
import shutil
import tempfile

import pytest

os.environ.setdefault("MPLBACKEND", "Agg")
# the NLP graphs the tests store (vibro_design.optimise.graph_cache): a folder of this run,
# never the user's cache; the commands the tests start inherit it
_NLP_CACHE = tempfile.mkdtemp(prefix="vibro-design-nlp-")
os.environ["VIBRO_DESIGN_CACHE"] = _NLP_CACHE
atexit.register(shutil.rmtree, _NLP_CACHE, True)


@pytest.fixture
def paper():
    from vibro_design import paper_design

    return paper_design()
