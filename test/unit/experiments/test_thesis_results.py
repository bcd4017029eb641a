"""The thesis's published numbers: Fig. 4.9's detected force per applied force, the text's own
ratios agreeing with the figure's rows."""
import pytest

from panda_sim.experiments import thesis_results as thesis


def test_a_row_of_fig_4_9_is_found_by_its_applied_force_in_any_number_type():
    assert thesis.thesis_detected_n([0, 0, -100]) == thesis.FIG_4_9_DETECTED_N[(0.0, 0.0, -100.0)]
    assert thesis.thesis_detected_n((0.0, 0.0, -50.0)) is None


@pytest.mark.parametrize("fz, ratio", sorted(thesis.TEXT_RATIOS.items()))
def test_the_texts_ratios_are_the_figures_z_rows(fz, ratio):
    detected = thesis.thesis_detected_n((0.0, 0.0, fz))[2]
    assert detected / fz == pytest.approx(ratio, abs=0.01)


def test_every_chapter_5_experiment_has_its_claim():
    assert set(thesis.CHAPTER5_CLAIMS) == {"workspace", "path", "stiffness", "force_control",
                                           "hand_guiding"}
