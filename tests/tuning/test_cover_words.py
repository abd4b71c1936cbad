"""The report's sentence about the weight's cover never claims more than the cover proof."""

from dataclasses import dataclass

from robust_pi.report.cover_words import cover_sentence
from robust_pi.uncertain.weighting.cover import CoverPiece


@dataclass(frozen=True)
class FakeCover:
    fully_proven: bool
    sampled_data_pieces: tuple = ()
    status: str = "PROVEN"
    sampled_data_status: str = "UNDECIDED"


def test_fully_proven_cover_is_stated_as_proven():
    assert "provably covers" in cover_sentence(FakeCover(fully_proven=True))


def test_open_pieces_are_named_as_not_proven():
    pieces = (CoverPiece(lo=0.0, hi=88.4, condition="c", proven=True), CoverPiece(lo=88.4, hi=628.3, condition="c", proven=False))
    text = cover_sentence(FakeCover(fully_proven=False, sampled_data_pieces=pieces))
    assert "Caveat" in text and "[88.4, 628.3]" in text and "provably covers" not in text


def test_missing_proof_is_not_called_proven():
    assert "not proven" in cover_sentence(None)
    assert "not fully proven" in cover_sentence(FakeCover(fully_proven=False))


def test_split_forms_state_their_own_set():
    """A proven cover of a split set names that set, not the rate-additive one it is not."""
    for form, words in (("relative", "(1 + c) W_0"), ("relative-delay", "(W_r, W_d)")):
        text = cover_sentence(FakeCover(fully_proven=True), form=form)
        assert words in text and "rate-additive" not in text and "every identified run" in text
    assert "rate-additive" in cover_sentence(FakeCover(fully_proven=True))
