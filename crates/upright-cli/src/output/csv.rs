//! CSV rows, written by the `csv` crate (quoting as RFC 4180 needs it: a field with
//! a comma, a quote or a line break is quoted, quotes doubled; `\n` line ends).
//! Rows are formatted one at a time so the batch runner can build them on its
//! worker threads and stream them in case order.

/// One CSV record, with its line end, from its fields.
pub fn row<I, F>(fields: I) -> String
where
    I: IntoIterator<Item = F>,
    F: AsRef<[u8]>,
{
    let mut w = ::csv::WriterBuilder::new()
        .flexible(true)
        .buffer_capacity(256)
        .from_writer(Vec::with_capacity(256));
    // Writing to a Vec cannot fail, and every field is valid UTF-8 text.
    w.write_record(fields).expect("writing to memory");
    let bytes = w.into_inner().expect("flushing to memory");
    String::from_utf8(bytes).expect("fields are UTF-8")
}

/// One field, quoted if it must be (for a row built piece by piece).
pub fn field(s: &str) -> String {
    let line = row([s]);
    let line = line.strip_suffix('\n').unwrap_or(&line);
    // The csv crate quotes a lone empty field (`""`) so the record is not a blank
    // line; inside a row an empty field is just empty.
    if line == "\"\"" {
        String::new()
    } else {
        line.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Quoting follows RFC 4180 and round-trips through a CSV reader.
    #[test]
    fn fields_are_quoted_only_when_they_must_be() {
        assert_eq!(field("plain"), "plain");
        assert_eq!(field(""), "");
        assert_eq!(field("a,b"), "\"a,b\"");
        assert_eq!(field("say \"hi\""), "\"say \"\"hi\"\"\"");
        assert_eq!(field("two\nlines"), "\"two\nlines\"");
        let line = row(["1", "a,b", "", "x\"y"]);
        assert_eq!(line, "1,\"a,b\",,\"x\"\"y\"\n");
        let mut r = ::csv::ReaderBuilder::new()
            .has_headers(false)
            .from_reader(line.as_bytes());
        let rec = r.records().next().unwrap().unwrap();
        assert_eq!(rec.iter().collect::<Vec<_>>(), ["1", "a,b", "", "x\"y"]);
    }
}
