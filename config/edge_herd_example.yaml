# Herd on the barn for `barntwin edge --herd config/edge_herd_example.yaml` (docs/edge.md).
# Give the head count and EITHER the entry date (day 1 of fattening; the growth phase and the
# herd's heat load follow the package's SARG reference day by day) OR the mean live weight on a
# date (the reference day with the nearest weight is taken, then the herd ages with it).
herd:
  n_head: 120
  entry_date: "2026-10-01"
  # mean_weight_kg: 420.0
  # weight_date: "2026-12-01"
