"""Contact geometry (rank 1, pure NumPy/SciPy/numba, no Exudyn, no matplotlib): profiles
(:mod:`~exurail.geometry.profiles`), profile files (:mod:`~exurail.geometry.readers`), the
wheel/rail placement (:mod:`~exurail.geometry.placement`), the contact search
(:mod:`~exurail.geometry.contact_search`), contact tables and their on-disk cache
(:mod:`~exurail.geometry.tables`, :mod:`~exurail.geometry.cache`), the cubic Hermite kernel
(:mod:`~exurail.geometry.interpolation`), exponential fits (:mod:`~exurail.geometry.expfit`) and
the equivalent conicity (:mod:`~exurail.geometry.conicity`)."""
