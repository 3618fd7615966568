# Default herd of the Qazvin Holstein bull barn for the growth model's BARN MODE
# (models/growth/barn_mode.py, HerdConfig). Feeds are names of the LiGAPS-Beef feed table
# (growth-model-spec.md 11.4; models/growth/feeds.py). Slot semantics as the original's diets
# (spec 7.2, 9.2 a): slot 1 takes fr of the intake, slot 2 fr of it (at most what is left),
# slot 3 the rest; q_kg is the offer in kg DM per head and day (20 = ad libitum).
herd:
  breed: holstein            # library 60 (barn-twin calibration, constants/breeds.py)
  sex: male
  n_head: 120
  entry_age_d: 1             # calves enter at birth (barn-physics sheet: 42 kg -> 700 kg path)
  entry_bw_kg: null          # null = the library birth weight (with individual variation)
  slaughter_kg: 600          # Holstein bulls ~500-600 kg (barn-physics sheet 7: Turkish trial
                             # optimum ~500-550 kg; EU bulls to 550 kg)
  restock: true              # a slaughtered bull's place is taken by a new calf the next day
  altitude_m: 1280           # Qazvin site -> 86.9 kPa (correction Q4)
  milk_end_d: 70             # Holstein bull calves weaned at ~8-10 weeks (common practice;
                             # the original weans at 210 d)
  birth_weight_cv: 0.08      # individual variation (seeded)
  potential_cv: 0.05         # of adult weight (genetic potential)
  thermo_solver: newton      # converged heat balance (original: damped, |BAL| < 0.1)
  tnz: per_animal            # lower/upper critical temperature per animal
  heat_split: animal         # CIGR 2002 animal-level sensible/latent split
  diet_program:
    # Two slots as the original's diets: slot 1 the concentrate (share fr), slot 2 the roughage
    # (fr = the rest). Mixtures are blends of table feeds, defined like the original's MIX
    # (DM-weighted column averages). Iranian feedlot feeds (barn-physics sheet 7): barley, maize
    # grain, maize silage, hay; CONCENTRATE (CP 182 g/kg) stands in for the oilseed-meal compound,
    # HAY (CP 172 g/kg) for alfalfa hay (no alfalfa entry in the LiGAPS feed table).
    # calf: milk (model, to milk_end_d) + starter concentrate with a little hay
    - name: starter
      from_age_d: 1
      slots:
        - {feed: CONCENTRATE, q_kg: 20, fr: 0.90}
        - {feed: HAY, q_kg: 20, fr: 0.10}
    # grower (CP ~143 g/kg, 60 % concentrate)
    - name: grower
      from_age_d: 91
      slots:
        - {feed: GROWER_CONC, blend: {CONCENTRATE: 0.7, BARLEY: 0.3}, q_kg: 20, fr: 0.60}
        - {feed: GROWER_FORAGE, blend: {MAIZESILAGE: 0.6, HAY: 0.4}, q_kg: 20, fr: 0.40}
    # finisher from 350 kg (CP ~122 g/kg, 75 % concentrate; sheet 7: 65-80 % when finishing)
    - name: finisher
      from_age_d: 91
      from_bw_kg: 350
      slots:
        - {feed: FINISH_CONC, blend: {BARLEY: 0.55, CONCENTRATE: 0.30, MAIZE: 0.15}, q_kg: 20, fr: 0.75}
        - {feed: MAIZESILAGE, q_kg: 20, fr: 0.25}
