//! Line and column of a key path in a TOML document (for error messages).

use toml_edit::{ImDocument, Item, Table, Value};

/// The parsed document with its spans.
pub struct SpanIndex {
    doc: Option<ImDocument<String>>,
}

/// 1-based line and column of byte offset `pos` in `text`.
pub fn line_col(text: &str, pos: usize) -> (usize, usize) {
    let pos = pos.min(text.len());
    let before = &text[..pos];
    let line = before.matches('\n').count() + 1;
    let col = before.rfind('\n').map_or(pos, |i| pos - i - 1) + 1;
    (line, col)
}

/// Splits `a.b[2].c` into `["a", "b", "[2]", "c"]`-like parts.
fn parts(path: &str) -> Vec<Part<'_>> {
    let mut out = Vec::new();
    for seg in path.split('.') {
        let (name, rest) = match seg.find('[') {
            Some(i) => (&seg[..i], &seg[i..]),
            None => (seg, ""),
        };
        if !name.is_empty() {
            out.push(Part::Key(name));
        }
        for idx in rest.split('[').filter(|s| !s.is_empty()) {
            if let Ok(i) = idx.trim_end_matches(']').parse() {
                out.push(Part::Index(i));
            }
        }
    }
    out
}

enum Part<'a> {
    Key(&'a str),
    Index(usize),
}

enum Node<'a> {
    Item(&'a Item),
    Value(&'a Value),
    Table(&'a Table),
}

impl Node<'_> {
    fn span(&self) -> Option<std::ops::Range<usize>> {
        match self {
            Node::Item(it) => it.span(),
            Node::Value(v) => v.span(),
            Node::Table(t) => t.span(),
        }
    }
}

impl SpanIndex {
    /// Indexes `text` (an unparsable text gives an empty index).
    pub fn new(text: &str) -> Self {
        Self { doc: ImDocument::parse(text.to_string()).ok() }
    }

    /// An index that knows no positions.
    pub fn empty() -> Self {
        Self { doc: None }
    }

    /// Byte span of the deepest existing prefix of `path` (the value if it exists, else its
    /// nearest parent).
    pub fn span(&self, path: &str) -> Option<std::ops::Range<usize>> {
        let doc = self.doc.as_ref()?;
        let mut node = Node::Table(doc.as_table());
        let mut best = None;
        for part in parts(path) {
            let next = match (&node, part) {
                (Node::Table(t), Part::Key(k)) => t.get(k).map(Node::Item),
                (Node::Item(Item::Table(t)), Part::Key(k)) => t.get(k).map(Node::Item),
                (Node::Item(Item::Value(Value::InlineTable(t))), Part::Key(k)) => t.get(k).map(Node::Value),
                (Node::Value(Value::InlineTable(t)), Part::Key(k)) => t.get(k).map(Node::Value),
                (Node::Item(Item::ArrayOfTables(a)), Part::Index(i)) => a.get(i).map(Node::Table),
                (Node::Item(Item::Value(Value::Array(a))), Part::Index(i)) => a.get(i).map(Node::Value),
                (Node::Value(Value::Array(a)), Part::Index(i)) => a.get(i).map(Node::Value),
                _ => None,
            };
            match next {
                Some(n) => {
                    if let Some(s) = n.span() {
                        best = Some(s);
                    }
                    node = n;
                }
                None => break,
            }
        }
        best
    }
}
