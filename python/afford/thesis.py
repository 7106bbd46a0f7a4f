"""Every number afford quotes from the thesis (Uğur 2006, chapter 6), in one place: the reports
set afford's results beside these, and the learning keeps the thesis's largest share of features.
"""

from __future__ import annotations

#: Figure 6.2: "around 94%" held-out accuracy for every behaviour.
ACCURACY = 0.94

#: Table 6.2, in Table 5.1's behaviour order: (tau, relevant features).
TABLE_6_2 = {"turn-sharp-left": (0.025, 121), "turn-left": (0.03, 106), "turn-smooth-left": (0.01, 341),
             "move-forward": (0.0175, 146), "turn-smooth-right": (0.0125, 250), "turn-right": (0.0125, 355),
             "turn-sharp-right": (0.02, 207)}

#: Section 6.2: "at most, 1.1% of the whole feature set is found to be relevant".
MAX_SHARE = 0.011

#: Section 6.2: what move-forward's perception saves at the three levels of section 5.4.
ECONOMY = {"scan_saved": 0.766, "grids_saved": 0.81, "features_saved": 0.91}

#: Table 6.3: move-forward success per category in the simple environment.
TABLE_6_3 = {"box": 0.00, "sphere": 1.00, "upright-cylinder": 0.00, "lying-cylinder": 0.53}

#: Table 6.4: accuracy (%) of each training case (rows, in its order: by size, then box, sphere,
#: upright cylinder, lying cylinder) on the test objects in that order (columns).
TABLE_6_4 = [
    [100, 0, 100, 53.4], [100, 0, 100, 53.4], [0, 100, 0, 46.6], [100, 0, 100, 53.3],
    [100, 83.8, 100, 94.7], [100, 100, 100, 86.4], [100, 0, 100, 53.4], [100, 83.8, 100, 95.6],
    [99.2, 100, 100, 85.9], [100, 100, 100, 93.8], [100, 83.8, 100, 94.7], [100, 100, 100, 86.4],
    [100, 100, 100, 95.6], [100, 83.8, 100, 95.6], [100, 100, 100, 94.7], [100, 100, 100, 94.7],
]
