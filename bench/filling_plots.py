"""Filling and emptying reproductions (thesis 6.4.2-6.4.3): figures like Figs. 6.6-6.9 and
the figures of merit, with and without the supply line and with b0 = 5.666 and 6.735.

    python bench/filling_plots.py OUT_DIR
"""

import json
import sys
from pathlib import Path

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402

from tensegrity_pneumatics.filling import simulate_emptying, simulate_filling  # noqa: E402
from tensegrity_pneumatics.parameters import load_parameters  # noqa: E402


def main(out: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    ax = None
    figures = {}
    for line in (False, True):
        for b0 in (5.666, 6.735):
            p = load_parameters(overrides={'muscle': {'volume_intercept': b0}})
            r = simulate_filling(p, supply_line=line)
            label = f"{'with' if line else 'no'} line, b0 = {b0}"
            ax = r.plot(ax, label=label)
            figures[label] = r.summary(p)
    ax[0].legend(fontsize=8)
    ax[0].figure.suptitle('filling from 1 to 7 bar abs (thesis Figs. 6.6-6.8)')
    ax[0].figure.savefig(out / 'filling.png', dpi=110)
    p = load_parameters()
    r = simulate_emptying(p)
    axe = r.plot(label='emptying')
    axe[0].figure.suptitle('emptying from 7 bar abs (thesis Fig. 6.9)')
    axe[0].figure.savefig(out / 'emptying.png', dpi=110)
    figures['emptying'] = r.summary(p)
    plt.close('all')
    (out / 'filling.json').write_text(json.dumps(figures, indent=2))
    for k, v in figures.items():
        print(
            f"{k:28s} peak flow {v['peak_flow_kg_s']:.4g} kg/s, Re {v['peak_reynolds']:.0f}, "
            f"f {v['friction_factor_at_peak']:.4f}, t90 {v['time_to_90_percent_s']:.2f} s"
        )


if __name__ == '__main__':
    main(Path(sys.argv[1] if len(sys.argv) > 1 else 'runs/filling'))
