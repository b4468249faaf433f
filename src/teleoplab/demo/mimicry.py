"""Demo section 20: a short chapter 2 mimicry study on simulated people.

Three simulated people (four without ``quick``) watch the robot trace each of the seven
numbered motions twice, three loops per viewing instead of 6-10; their markers are captured,
preprocessed and the four validation tests of 2.5 run on the four models, as in
``teleoplab study mimicry``. Every number and sentence below is computed by this run.
"""

from __future__ import annotations

from pathlib import Path

from teleoplab.demo import DemoSection, Figure

ORDER = 20


def run(out_dir: Path, *, quick: bool, seed: int) -> DemoSection:
    from teleoplab.studies.mimicry.study import STUDY, MimicryStudyConfig

    config = MimicryStudyConfig.quick(seed=seed, progress=False)
    if not quick:
        config = MimicryStudyConfig(subjects=4, loops=4, seed=seed, progress=False)
    subjects = config.subjects
    results = STUDY.analyze(STUDY.run(config, out_dir), config)
    paths = {p.stem: p for p in STUDY.report(results, out_dir)}
    means = results.mean_errors_m() * 1000
    numbers: dict[str, float | int | str | bool] = {
        f"test {t} mean error [mm] {m}": round(float(means.loc[t, m]), 1)
        for t in means.index
        for m in means.columns
    }
    for test, anova in results.anovas.items():
        e = anova.effects["model"]
        numbers[f"test {test} ANOVA F({e.df:.0f},{e.df_resid:.0f}), p"] = f"{e.f:.2f}, {e.p:.3g}"
    best = means.loc[3].drop("cartesian").idxmin()
    summary = (
        f"{subjects} simulated people, 14 short recordings each. Within subjects (test 3, "
        f"leave one recording out) Cartesian scaling errs {means.loc[3, 'cartesian']:.1f} mm and "
        f"the best data-driven model ({best}) {means.loc[3, best]:.1f} mm; across subjects "
        f"(test 4) the errors are {', '.join(f'{m} {v:.1f}' for m, v in means.loc[4].items())} "
        "mm. The simulated people know nothing of the models: the differences come from each "
        "person's own comfortable mapping, Ghez-type directional errors, drift and lag."
    )
    figures = [
        Figure(str(paths["fig_2_3_errors"]), "Fig. 2.3 of this run: mean error of each model "
               "in each validation test; brackets mark pairs Tukey-Kramer found different."),
        Figure(str(paths["fig_2_10_variable_similarity"]), "Fig. 2.10 of this run: each "
               "simulated subject's variable-similarity mapping as a warp of their workspace."),
    ]  # fmt: skip
    return DemoSection("Calibration by mimicry: the chapter 2 study (short)", summary, figures,
                       numbers)  # fmt: skip
