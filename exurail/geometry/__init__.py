"""Contact geometry (rank 1, pure NumPy/SciPy/numba, no Exudyn, no matplotlib): profiles
(:mod:`~exurail.geometry.profiles`: :mod:`~exurail.geometry.profile_spline`,
:mod:`~exurail.geometry.profile_checks`, :mod:`~exurail.geometry.wheel_profiles`,
:mod:`~exurail.geometry.rail_profiles`), profile files (:mod:`~exurail.geometry.readers`), the
wheel/rail placement (:mod:`~exurail.geometry.placement`), the contact search
(:mod:`~exurail.geometry.contact_search`), contact tables and their on-disk cache
(:mod:`~exurail.geometry.tables`: :mod:`~exurail.geometry.table_layout`,
:mod:`~exurail.geometry.lut_interpolation`, :mod:`~exurail.geometry.two_point`;
:mod:`~exurail.geometry.cache`), the cubic Hermite kernel
(:mod:`~exurail.geometry.interpolation`), exponential fits (:mod:`~exurail.geometry.expfit`) and
the equivalent conicity (:mod:`~exurail.geometry.conicity`)."""
