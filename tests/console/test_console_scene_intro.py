"""A scene's name and description are said when it is loaded, in the console's language."""

from __future__ import annotations

from app.config import ROOT, load_config
from app.phrasing import Phraser
from app.trial.runner import TrialRunner
from app.trial.script import load_script


def _said_at_start(tmp_path, language: str) -> list[str]:
    script = tmp_path / f"{language}.yaml"
    script.write_text(f"name: intro\nscene: {ROOT / 'scenes' / 'living_room.yaml'}\n"
                      "speech: text\nsteps:\n  - wait: {event: scan_done, timeout: 60}\n",
                      encoding="utf-8")
    config = load_config(overrides={"speech": {"language": language}})
    runner = TrialRunner(load_script(script, config), config, tmp_path / f"{language}.jsonl",
                         out=lambda line: None, show_said=False)
    runner.run()
    return [text for text, _ in runner.said]


def test_the_description_follows_the_scene_s_name(tmp_path):
    en = _said_at_start(tmp_path, "en")
    assert en[0] == "Simulated scene: living room"
    assert en[1].startswith("A living room 6 by 5 metres: a sofa along the left wall")
    es = _said_at_start(tmp_path, "es")
    p = Phraser("es")
    assert es[0] == "Escena simulada: salón"
    assert es[1] == " ".join(p.scene_description("living_room", "").split())
    assert es[1].startswith("Un salón de 6 por 5 metros")
