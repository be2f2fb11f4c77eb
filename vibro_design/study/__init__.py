"""Study runner: a study file (``studies/*.toml``) -> a results folder.

- :mod:`.schema`    the study file's schema (pydantic), :func:`load_study`
- :mod:`.store`     per-point atomic storage, resume
- :mod:`.executors` serial, local processes, Dask behind one interface
- :mod:`.runner`    the epsilon-constraint sweep, the tables, the results folder
- :mod:`.front`     non-dominated filter, exact 2-D hypervolume
- :mod:`.plots`     the figures
"""
