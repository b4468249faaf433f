"""Plan a study before running it: its power, from many simulated studies (issue 19).

``teleoplab study power NAME`` runs, for each subject count of a grid, many independent
simulated studies of study NAME (each the full protocol on its own population, then the
study's own analysis) and counts how often each effect the study tests comes out significant.
:mod:`.plan` (the grid and its seeds), :mod:`.task` (one study), :mod:`.cluster` (Dask,
local or not), :mod:`.store` (each study on disk as it finishes: resumable), :mod:`.grid`
(all of it), :mod:`.summary` (power and its interval), :mod:`.figures` and :mod:`.report`
(power.csv, the curves, the page). docs/power.md says how to use it and what it means.
"""
