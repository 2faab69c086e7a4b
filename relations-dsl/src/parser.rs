//! Recursive-descent parser: tokens → [`ast::Form`](crate::ast::Form).

use crate::ast::*;
use crate::diagnostic::{Diagnostic, Span};
use crate::lexer::{Tok, Token, lex};

/// Parses a whole `.rel` source.
pub fn parse(source: &str) -> Result<Form, Diagnostic> {
    let tokens = lex(source)?;
    let mut p = Parser {
        tokens,
        pos: 0,
        eof: Span::new(source.len(), source.len()),
    };
    p.form()
}

struct Parser {
    tokens: Vec<Token>,
    pos: usize,
    eof: Span,
}

fn describe(tok: Option<&Token>) -> String {
    match tok.map(|t| &t.tok) {
        None => "end of file".into(),
        Some(Tok::Ident(s)) => format!("`{s}`"),
        Some(Tok::Number(n)) => format!("`{n}`"),
        Some(Tok::Doc(_)) => "a doc comment".into(),
        Some(Tok::Punct(p)) => format!("`{p}`"),
    }
}

impl Parser {
    fn peek(&self) -> Option<&Token> {
        self.tokens.get(self.pos)
    }

    fn span(&self) -> Span {
        self.peek().map_or(self.eof, |t| t.span)
    }

    fn prev_span(&self) -> Span {
        self.pos
            .checked_sub(1)
            .map_or(self.eof, |i| self.tokens[i].span)
    }

    fn error<T>(&self, expected: &str) -> Result<T, Diagnostic> {
        Err(Diagnostic::new(
            self.span(),
            format!("expected {expected}, found {}", describe(self.peek())),
            format!("expected {expected}"),
        ))
    }

    fn is_punct(&self, p: &str) -> bool {
        matches!(self.peek(), Some(Token { tok: Tok::Punct(q), .. }) if *q == p)
    }

    fn is_keyword(&self, k: &str) -> bool {
        matches!(self.peek(), Some(Token { tok: Tok::Ident(q), .. }) if q == k)
    }

    fn eat_punct(&mut self, p: &str) -> bool {
        let hit = self.is_punct(p);
        if hit {
            self.pos += 1;
        }
        hit
    }

    fn expect_punct(&mut self, p: &str) -> Result<Span, Diagnostic> {
        if self.eat_punct(p) {
            Ok(self.prev_span())
        } else {
            self.error(&format!("`{p}`"))
        }
    }

    fn ident(&mut self, what: &str) -> Result<Ident, Diagnostic> {
        match self.peek() {
            Some(Token {
                tok: Tok::Ident(name),
                span,
            }) => {
                let id = Ident {
                    name: name.clone(),
                    span: *span,
                };
                self.pos += 1;
                Ok(id)
            }
            _ => self.error(what),
        }
    }

    fn keyword(&mut self, k: &str) -> Result<Ident, Diagnostic> {
        if self.is_keyword(k) {
            self.ident(k)
        } else {
            self.error(&format!("`{k}`"))
        }
    }

    fn integer(&mut self, what: &str) -> Result<(usize, Span), Diagnostic> {
        match self.peek() {
            Some(Token {
                tok: Tok::Number(n),
                span,
            }) if n.fract() == 0.0 && *n >= 0.0 => {
                let out = (*n as usize, *span);
                self.pos += 1;
                Ok(out)
            }
            _ => self.error(what),
        }
    }

    fn form(&mut self) -> Result<Form, Diagnostic> {
        let mut docs = Vec::new();
        while let Some(Token {
            tok: Tok::Doc(d), ..
        }) = self.peek()
        {
            docs.push(d.clone());
            self.pos += 1;
        }
        self.keyword("form")?;
        let name = self.ident("the form's name")?;
        let header = if self.eat_punct("=") {
            Header::Derived(self.ident("the name of the form whose map this form takes")?)
        } else {
            if !self.is_punct("(") {
                return self.error("`(` and the operands, or `= BASE` to take another form's map");
            }
            self.expect_punct("(")?;
            let subject = self.operand()?;
            self.expect_punct(",")?;
            let reference = self.operand()?;
            self.expect_punct(")")?;
            Header::Map { subject, reference }
        };
        self.expect_punct("{")?;
        let mut items = Vec::new();
        while !self.is_punct("}") {
            if self.peek().is_none() {
                return self.error("`}` closing the form");
            }
            items.push(self.item()?);
        }
        let end = self.expect_punct("}")?;
        if self.peek().is_some() {
            return self.error("end of file after the form");
        }
        Ok(Form {
            docs,
            name,
            header,
            items,
            end,
        })
    }

    fn operand(&mut self) -> Result<Operand, Diagnostic> {
        let name = self.ident("an operand name")?;
        self.expect_punct(":")?;
        let kind = self.ident("a primitive kind")?;
        Ok(Operand { name, kind })
    }

    fn item(&mut self) -> Result<Item, Diagnostic> {
        let head = self.ident("a body item (`let`, `output`, `rank`, …)")?;
        let item = match head.name.as_str() {
            "branch" => Item::Branch(self.ident("a branch name")?),
            "param" => {
                let name = self.ident("a parameter name")?;
                self.expect_punct(":")?;
                let quantity = self.ident("`length` or `angle`")?;
                let default = if self.eat_punct("=") {
                    Some(self.quantity()?)
                } else {
                    None
                };
                let within = if self.is_keyword("within") {
                    self.pos += 1;
                    Some(self.quantity()?)
                } else {
                    None
                };
                Item::Param {
                    name,
                    quantity,
                    default,
                    within,
                }
            }
            "let" => {
                let name = self.ident("a name")?;
                self.expect_punct("=")?;
                Item::Let(name, self.expr()?)
            }
            "output" => {
                let name = self.ident("the output's name")?;
                self.expect_punct("=")?;
                Item::Output(name, self.expr()?)
            }
            "sense" => {
                let mut senses = vec![self.ident("`equality` or `inequality`")?];
                while self.eat_punct(",") {
                    senses.push(self.ident("`equality` or `inequality`")?);
                }
                Item::Sense(senses)
            }
            "rank" => {
                let (n, span) = self.integer("a whole number")?;
                Item::Rank(n, span)
            }
            "preserves" => {
                let start = self.span();
                let mut gens = Vec::new();
                if self.is_keyword("nothing") {
                    self.pos += 1;
                } else {
                    gens.push(self.generator()?);
                    while self.eat_punct(",") {
                        gens.push(self.generator()?);
                    }
                }
                Item::Preserves(gens, start.to(self.prev_span()))
            }
            "complete" => {
                let start = self.span();
                let sense = match (self.peek(), self.tokens.get(self.pos + 1)) {
                    (
                        Some(Token {
                            tok: Tok::Ident(_), ..
                        }),
                        Some(Token {
                            tok: Tok::Punct(":"),
                            ..
                        }),
                    ) => {
                        let s = self.ident("a sense")?;
                        self.pos += 1;
                        Some(s)
                    }
                    _ => None,
                };
                let mut atoms = vec![self.atom()?];
                while self.is_keyword("and") {
                    self.pos += 1;
                    atoms.push(self.atom()?);
                }
                Item::Complete(sense, atoms, start.to(self.prev_span()))
            }
            "register" => Item::Register(self.registration(head.span)?),
            "monitor" => Item::Monitor(head.span),
            "capture" => {
                let target = self.ident("`subject` or `reference`, the operand captured")?;
                self.expect_punct("=")?;
                let source = self.ident("the operand it is captured from")?;
                Item::Capture {
                    span: head.span.to(source.span),
                    target,
                    source,
                }
            }
            "progress" => {
                let output = self.ident("the output's name")?;
                self.expect_punct("[")?;
                let (index, _) = self.integer("a component index")?;
                let end = self.expect_punct("]")?;
                let to = if self.is_keyword("to") {
                    self.pos += 1;
                    Some(self.ident("the parameter that sets where the progress ends")?)
                } else {
                    None
                };
                Item::Progress {
                    span: output.span.to(to.as_ref().map_or(end, |t| t.span)),
                    output,
                    index,
                    to,
                }
            }
            other => {
                return Err(Diagnostic::new(
                    head.span,
                    format!("unknown item `{other}`"),
                    "not an item of a relation form",
                )
                .with_note(
                    "items are `branch`, `param`, `let`, `output`, `sense`, `rank`, `preserves`, `complete`, `register`, `monitor`, `capture`, `progress`",
                ));
            }
        };
        self.expect_punct(";")?;
        Ok(item)
    }

    fn registration(&mut self, keyword: Span) -> Result<Registration, Diagnostic> {
        let relation = self.ident("a relation type (`ALIGN_AFFORDANCES`, …)")?;
        let mode = if self.is_keyword("mode") {
            self.pos += 1;
            Some(self.ident("the alignment condition that selects this form")?)
        } else {
            None
        };
        let mut defaults = Vec::new();
        if self.is_keyword("default") {
            self.pos += 1;
            loop {
                let name = self.ident("a parameter name")?;
                self.expect_punct("=")?;
                defaults.push((name, self.quantity()?));
                if !self.eat_punct(",") {
                    break;
                }
            }
        }
        Ok(Registration {
            relation,
            mode,
            defaults,
            keyword,
        })
    }

    fn quantity(&mut self) -> Result<Quantity, Diagnostic> {
        let start = self.span();
        let negative = self.eat_punct("-");
        let value = match self.peek() {
            Some(Token {
                tok: Tok::Number(n),
                ..
            }) => *n,
            _ => return self.error("a number"),
        };
        self.pos += 1;
        let unit = match self.peek() {
            Some(Token {
                tok: Tok::Ident(u),
                span,
            }) if crate::units::is_unit(u) => {
                let id = Ident {
                    name: u.clone(),
                    span: *span,
                };
                self.pos += 1;
                Some(id)
            }
            _ => None,
        };
        let value = if negative { -value } else { value };
        Ok(Quantity {
            value,
            unit,
            span: start.to(self.prev_span()),
        })
    }

    fn generator(&mut self) -> Result<Generator, Diagnostic> {
        let motion = self.ident("`translate` or `rotate`")?;
        self.expect_punct("(")?;
        let (feature, operand) = if self.is_keyword("all") {
            self.pos += 1;
            (None, None)
        } else {
            let feature = self.ident("`all`, `axis(…)` or `plane(…)`")?;
            self.expect_punct("(")?;
            let operand = self.ident("an operand")?;
            self.expect_punct(")")?;
            (Some(feature), Some(operand))
        };
        self.expect_punct(")")?;
        Ok(Generator {
            span: motion.span.to(self.prev_span()),
            motion,
            feature,
            operand,
        })
    }

    fn atom(&mut self) -> Result<Atom, Diagnostic> {
        let start = self.span();
        let measure = if self.eat_punct("|") {
            let output = self.ident("the output's name")?;
            let range = if self.eat_punct("[") {
                let (a, _) = self.integer("a component index")?;
                let b = if self.eat_punct("..") {
                    self.integer("a range end")?.0
                } else {
                    a + 1
                };
                self.expect_punct("]")?;
                Some((a, b))
            } else {
                None
            };
            self.expect_punct("|")?;
            Measure::Norm {
                output,
                range,
                span: start.to(self.prev_span()),
            }
        } else {
            let output = self.ident("`|x…|` or `x[i]`")?;
            self.expect_punct("[")?;
            let (index, _) = self.integer("a component index")?;
            self.expect_punct("]")?;
            Measure::Component {
                output,
                index,
                span: start.to(self.prev_span()),
            }
        };
        let cmp = if self.eat_punct("<=") {
            Cmp::Le
        } else if self.eat_punct(">=") {
            Cmp::Ge
        } else if self.eat_punct("<") {
            Cmp::Lt
        } else if self.eat_punct(">") {
            Cmp::Gt
        } else {
            return self.error("a comparison (`<`, `<=`, `>`, `>=`)");
        };
        let bound = match self.peek() {
            Some(Token {
                tok: Tok::Ident(name),
                ..
            }) if !crate::units::is_unit(name) => Bound::Param(self.ident("a parameter")?),
            _ => Bound::Quantity(self.quantity()?),
        };
        Ok(Atom {
            measure,
            cmp,
            bound,
            span: start.to(self.prev_span()),
        })
    }

    fn expr(&mut self) -> Result<Expr, Diagnostic> {
        let mut lhs = self.term()?;
        loop {
            let op = if self.eat_punct("+") {
                BinaryOp::Add
            } else if self.eat_punct("-") {
                BinaryOp::Sub
            } else {
                return Ok(lhs);
            };
            let rhs = self.term()?;
            let span = lhs.span().to(rhs.span());
            lhs = Expr::Binary(op, Box::new(lhs), Box::new(rhs), span);
        }
    }

    fn term(&mut self) -> Result<Expr, Diagnostic> {
        let mut lhs = self.wedge()?;
        loop {
            let op = if self.eat_punct("*") {
                BinaryOp::Mul
            } else if self.eat_punct("/") {
                BinaryOp::Div
            } else {
                return Ok(lhs);
            };
            let rhs = self.wedge()?;
            let span = lhs.span().to(rhs.span());
            lhs = Expr::Binary(op, Box::new(lhs), Box::new(rhs), span);
        }
    }

    fn wedge(&mut self) -> Result<Expr, Diagnostic> {
        let mut lhs = self.inner()?;
        while self.eat_punct("^") {
            let rhs = self.inner()?;
            let span = lhs.span().to(rhs.span());
            lhs = Expr::Binary(BinaryOp::Outer, Box::new(lhs), Box::new(rhs), span);
        }
        Ok(lhs)
    }

    fn inner(&mut self) -> Result<Expr, Diagnostic> {
        let mut lhs = self.unary()?;
        while self.eat_punct("|") {
            let rhs = self.unary()?;
            let span = lhs.span().to(rhs.span());
            lhs = Expr::Binary(BinaryOp::Inner, Box::new(lhs), Box::new(rhs), span);
        }
        Ok(lhs)
    }

    fn unary(&mut self) -> Result<Expr, Diagnostic> {
        let start = self.span();
        let op = if self.eat_punct("-") {
            UnaryOp::Neg
        } else if self.eat_punct("~") {
            UnaryOp::Reverse
        } else {
            return self.postfix();
        };
        let inner = self.unary()?;
        let span = start.to(inner.span());
        Ok(Expr::Unary(op, Box::new(inner), span))
    }

    fn postfix(&mut self) -> Result<Expr, Diagnostic> {
        let mut e = self.primary()?;
        while self.eat_punct("[") {
            let mut blades = vec![self.ident("a blade name or part (`e1`, `e2inf`, `moment`)")?];
            while self.eat_punct(",") {
                blades.push(self.ident("a blade name")?);
            }
            self.expect_punct("]")?;
            let span = e.span().to(self.prev_span());
            e = Expr::Index(Box::new(e), blades, span);
        }
        Ok(e)
    }

    fn primary(&mut self) -> Result<Expr, Diagnostic> {
        match self.peek().map(|t| t.tok.clone()) {
            Some(Tok::Number(_)) => Ok(Expr::Number(self.quantity()?)),
            Some(Tok::Ident(_)) => {
                let name = self.ident("a name")?;
                if self.eat_punct("(") {
                    let mut args = Vec::new();
                    if !self.is_punct(")") {
                        args.push(self.expr()?);
                        while self.eat_punct(",") {
                            args.push(self.expr()?);
                        }
                    }
                    self.expect_punct(")")?;
                    let span = name.span.to(self.prev_span());
                    Ok(Expr::Call(name, args, span))
                } else {
                    Ok(Expr::Name(name))
                }
            }
            Some(Tok::Punct("(")) => {
                let start = self.span();
                self.pos += 1;
                let e = self.expr()?;
                self.expect_punct(")")?;
                // The parentheses belong to the expression: a component's label is its text.
                Ok(e.spanning(start.to(self.prev_span())))
            }
            Some(Tok::Punct("[")) => {
                let start = self.span();
                self.pos += 1;
                let mut items = vec![self.expr()?];
                while self.eat_punct(",") {
                    items.push(self.expr()?);
                }
                self.expect_punct("]")?;
                Ok(Expr::List(items, start.to(self.prev_span())))
            }
            _ => self.error("an expression"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_a_small_form() {
        let src = "/// Doc.\nform f(S: Point, R: Plane) {\n  param gap: length = 5 mm;\n  output x = [point(S) | plane(R) - gap];\n  sense equality, inequality;\n  rank 1;\n  preserves translate(plane(R)), rotate(all);\n  complete |x[0]| < 1 mm and x[0] >= -2 mm;\n}\n";
        let f = parse(src).unwrap();
        assert_eq!(f.docs, vec!["Doc.".to_string()]);
        assert_eq!(f.items.len(), 6);
        assert!(matches!(&f.items[3], Item::Rank(1, _)));
    }

    #[test]
    fn reports_the_offending_token() {
        let src = "form f(S: Point, R: Plane) { rank ; }";
        let err = parse(src).unwrap_err();
        assert_eq!(&src[err.span.start..err.span.end], ";");
    }
}
