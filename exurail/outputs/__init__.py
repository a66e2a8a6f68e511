"""Results, statistics and figures (rank 3): run results and their CSV and summary
(:mod:`~exurail.outputs.results`), statistics (:mod:`~exurail.outputs.stats`), the figures
(:mod:`~exurail.outputs.figures`, on :mod:`~exurail.outputs.plots`) and the progress display
(:mod:`~exurail.outputs.progress`)."""
