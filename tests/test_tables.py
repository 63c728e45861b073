"""CSV tables of numbers (start poses, odometry logs): encodings, empty files, numbers float32 cannot hold."""

import pytest

from dockbot.data.tables import read_number_table
from dockbot.errors import DockbotError

COLUMNS = ("x", "y", "phi")


def test_a_byte_order_mark_as_spreadsheets_write_it_is_read(tmp_path):
    path = tmp_path / "starts.csv"
    path.write_bytes("x,y,phi\n6,0,0.5\n".encode("utf-8-sig"))
    assert read_number_table(path, COLUMNS, "starts file") == [[6.0, 0.0, 0.5]]


@pytest.mark.parametrize(
    ("content", "needle"),
    [
        ("x,y,phi\n6,0,0\n".encode("utf-16"), "is not UTF-8 text"),
        (b"x,y,phi\n6,0,\xff\n", "is not UTF-8 text (byte"),
        (b"", "is empty; it needs a header line x,y,phi"),
        (b"x,y,phi\n6,-1e39,0\n", "line 2: x,y,phi must be finite numbers of at most"),
        (b"x,y,phi\n6,inf,0\n", "line 2: x,y,phi must be finite numbers"),
    ],
)
def test_unreadable_tables_are_one_clear_error_naming_the_file(tmp_path, content, needle):
    path = tmp_path / "starts.csv"
    path.write_bytes(content)
    with pytest.raises(DockbotError, match="starts file .*starts.csv") as error:
        read_number_table(path, COLUMNS, "starts file")
    assert needle in str(error.value)
