//! Splitting RRL source into tokens, line by line.
//!
//! A line is: an optional line label (an unsigned integer, as the numbers in
//! the margin of Nemec & Zlajpah 1994 Fig. 8), then words, numbers and `=` signs separated
//! by blanks, then an optional comment from `*` to the end of the line. A
//! token is a maximal run of characters that are neither blank nor `=` nor
//! `*`; it is a *word* if it starts with a letter or `_` (and then holds
//! only letters, digits and `_`), a *number* if it starts with a digit, a
//! sign or a point. Columns count characters from 1.

use super::error::{ErrorKind, ProgramError};

/// What a token is.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum TokenKind {
    /// A command or keyword, as written (compared without regard to case).
    Word(String),
    /// A decimal number, with the text it was written as.
    Number {
        /// The value.
        value: f64,
        /// Whether it was written as an unsigned integer (`12`, not `12.0`,
        /// `+12` or `1e1`).
        integer: bool,
    },
    /// `=`.
    Equals,
}

/// A token and where it starts.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Token {
    /// What it is.
    pub(crate) kind: TokenKind,
    /// The text as written.
    pub(crate) text: String,
    /// 1-based column of its first character.
    pub(crate) column: usize,
}

/// One source line, tokenised.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Line {
    /// 1-based line number in the file.
    pub(crate) number: usize,
    /// The tokens after the label, before the comment.
    pub(crate) tokens: Vec<Token>,
    /// The column just after the last character before the comment (where
    /// a missing argument would have gone).
    pub(crate) end_column: usize,
}

fn is_delimiter(c: char) -> bool {
    c.is_whitespace() || c == '=' || c == '*'
}

/// Whether `text` is a decimal number as RRL writes it: an optional sign,
/// digits with at most one decimal point (at least one digit), an optional
/// exponent `e`/`E` with an optional sign and digits.
fn is_decimal(text: &str) -> bool {
    let b = text.as_bytes();
    let mut i = 0;
    if matches!(b.first(), Some(b'+' | b'-')) {
        i += 1;
    }
    let (mut digits, mut point) = (0, false);
    while let Some(&c) = b.get(i) {
        match c {
            b'0'..=b'9' => digits += 1,
            b'.' if !point => point = true,
            _ => break,
        }
        i += 1;
    }
    if digits == 0 {
        return false;
    }
    if matches!(b.get(i), Some(b'e' | b'E')) {
        i += 1;
        if matches!(b.get(i), Some(b'+' | b'-')) {
            i += 1;
        }
        let start = i;
        while matches!(b.get(i), Some(b'0'..=b'9')) {
            i += 1;
        }
        if i == start {
            return false;
        }
    }
    i == b.len()
}

fn classify(text: &str, line: usize, column: usize) -> Result<TokenKind, ProgramError> {
    let first = text.chars().next().unwrap_or(' ');
    if first.is_alphabetic() || first == '_' {
        if let Some((offset, c)) = text.char_indices().find(|&(_, c)| !(c.is_alphanumeric() || c == '_')) {
            let col = column + text[..offset].chars().count();
            return Err(ProgramError::new(line, col, ErrorKind::UnexpectedCharacter { found: c }));
        }
        return Ok(TokenKind::Word(text.to_string()));
    }
    if first.is_ascii_digit() || matches!(first, '+' | '-' | '.') {
        let value = if is_decimal(text) { text.parse::<f64>().ok().filter(|v| v.is_finite()) } else { None };
        return match value {
            Some(value) => Ok(TokenKind::Number { value, integer: text.bytes().all(|b| b.is_ascii_digit()) }),
            None => Err(ProgramError::new(line, column, ErrorKind::BadNumber { text: text.to_string() })),
        };
    }
    Err(ProgramError::new(line, column, ErrorKind::UnexpectedCharacter { found: first }))
}

/// Tokenises one line (`number` is its 1-based line number).
pub(crate) fn lex_line(number: usize, source: &str) -> Result<Line, ProgramError> {
    let chars: Vec<char> = source.chars().collect();
    let mut tokens = Vec::new();
    let mut end_column = 1;
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        if c.is_whitespace() {
            i += 1;
        } else if c == '*' {
            break;
        } else if c == '=' {
            tokens.push(Token { kind: TokenKind::Equals, text: "=".into(), column: i + 1 });
            i += 1;
            end_column = i + 1;
        } else {
            let start = i;
            while i < chars.len() && !is_delimiter(chars[i]) {
                i += 1;
            }
            let text: String = chars[start..i].iter().collect();
            let kind = classify(&text, number, start + 1)?;
            tokens.push(Token { kind, text, column: start + 1 });
            end_column = i + 1;
        }
    }
    // A leading unsigned integer is a line label (Nemec & Zlajpah 1994 Fig. 8 numbers its
    // lines); a statement never starts with a number.
    if matches!(tokens.first(), Some(Token { kind: TokenKind::Number { integer: true, .. }, .. })) {
        tokens.remove(0);
    }
    Ok(Line { number, tokens, end_column })
}

/// Tokenises a whole source text. Line ends are `\n` or `\r\n`.
pub(crate) fn lex(source: &str) -> Result<Vec<Line>, ProgramError> {
    source.lines().enumerate().map(|(i, text)| lex_line(i + 1, text)).collect()
}
