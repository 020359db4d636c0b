import pytest

from server import FakeClock, ParticipantError, Session, check_participant_id


@pytest.mark.parametrize("good", ["P07", "P1", "NRL123", "ABCD9999"])
def test_pseudonyms_are_accepted(good):
    assert check_participant_id(good) == good


@pytest.mark.parametrize("bad", ["Anna Smith", "anna", "p07", "P", "07", "P12345", "ABCDE1", "P07 ", "../P1", "", None, 7])
def test_other_ids_are_refused_saying_what_is_allowed(bad):
    with pytest.raises(ParticipantError) as exc:
        check_participant_id(bad)
    msg = str(exc.value)
    assert "1-4 capital letters" in msg and "'P07'" in msg


def test_a_name_gets_a_message_that_names_must_not_be_used():
    with pytest.raises(ParticipantError, match="Names"):
        check_participant_id("John Doe")


def test_register_refuses_names_and_duplicates(tmp_path):
    with Session.create(tmp_path / "s", seed=1, clock=FakeClock()) as session:
        with pytest.raises(ParticipantError):
            session.register_participant("Maria")
        session.register_participant("P01")
        with pytest.raises(ParticipantError, match="already registered"):
            session.register_participant("P01")
        with pytest.raises(ParticipantError, match="unknown participant 'P02'; registered: P01"):
            session.participant("P02")
        assert [p.id for p in session.participants()] == ["P01"]
