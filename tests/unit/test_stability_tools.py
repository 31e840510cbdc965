import json

from tensegrity_control import stability_cli, stability_plots


def test_stability_cli_json(capsys):
    assert (
        stability_cli.main(
            [
                '--mass',
                '12',
                '--stiffness',
                '1e3',
                '--damping',
                '50',
                '--speed',
                '0.014',
                '--tolerance',
                '1e-3',
                '--json',
            ]
        )
        == 0
    )
    report = json.loads(capsys.readouterr().out)
    assert round(report['criterion'], 2) == 1.69 and report['stable'] is False


def test_stability_cli_rejects_bad_input(capsys):
    assert (
        stability_cli.main(
            ['--mass', '-1', '--stiffness', '1e3', '--damping', '50', '--speed', '0.014']
        )
        == 2
    )
    assert 'mass' in capsys.readouterr().err


def test_plots_written(tmp_path):
    paths = stability_plots.write_all(tmp_path)
    assert len(paths) == 8
    assert all(p.stat().st_size > 10_000 for p in paths)
