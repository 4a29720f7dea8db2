//! What the robot knows about a person beyond their face: the attributes that the
//! proxemics model (`crate::proxemics`) reads. Each one may be unknown; nothing is guessed.
//!
//! The attributes are those of the study the proxemics model follows: gender, age, robot
//! experience on a 1–5 scale, writing hand and pet ownership.

use std::fmt;

/// A person's gender as they gave it. The study recorded female and male; `Other` is kept
/// as given and the proxemics model treats it as unknown.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Gender {
    Female,
    Male,
    Other,
}

/// The hand a person writes with.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Hand {
    Left,
    Right,
}

/// The attributes a person's profile may hold; `None` is unknown.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Profile {
    pub gender: Option<Gender>,
    /// Years.
    pub age: Option<u32>,
    /// Experience with robots, 1 (none) to 5 (works with them).
    pub robot_experience: Option<u8>,
    pub writing_hand: Option<Hand>,
    pub has_pets: Option<bool>,
}

/// The names of the attributes, as `arbor faces set` and `enrol` take them.
pub const ATTRIBUTES: [&str; 5] = ["gender", "age", "robot_experience", "writing_hand", "has_pets"];

/// The oldest age a profile accepts, years.
pub const MAX_AGE: u32 = 120;

/// Why an attribute's value was refused.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ProfileError {
    #[error("unknown attribute `{name}`")]
    UnknownAttribute { name: String, suggestion: Option<String> },
    #[error("`{attribute}` cannot be `{value}`: {expected}")]
    BadValue { attribute: &'static str, value: String, expected: &'static str },
}

impl ProfileError {
    /// What to write instead, for the `hint` under the error.
    pub fn hint(&self) -> String {
        match self {
            ProfileError::UnknownAttribute { suggestion: Some(s), .. } => format!("did you mean `{s}`?"),
            ProfileError::UnknownAttribute { .. } => format!("the attributes are {}", ATTRIBUTES.join(", ")),
            ProfileError::BadValue { .. } => "write `unknown` to forget a value".to_string(),
        }
    }
}

impl Profile {
    /// Whether nothing is known.
    pub fn is_empty(&self) -> bool {
        *self == Profile::default()
    }

    /// Sets one attribute from its text (`unknown` forgets it).
    pub fn set(&mut self, attribute: &str, value: &str) -> Result<(), ProfileError> {
        let value = value.trim();
        let unknown = value.eq_ignore_ascii_case("unknown");
        let bad = |attribute: &'static str, expected: &'static str| ProfileError::BadValue {
            attribute,
            value: value.to_string(),
            expected,
        };
        match attribute {
            "gender" => {
                self.gender = if unknown {
                    None
                } else {
                    Some(parse_gender(value).ok_or_else(|| bad("gender", "female, male or other"))?)
                }
            }
            "age" => {
                self.age = if unknown {
                    None
                } else {
                    let expected = "a whole number of years, 0 to 120";
                    let age: u32 = value.parse().map_err(|_| bad("age", expected))?;
                    if age > MAX_AGE {
                        return Err(bad("age", expected));
                    }
                    Some(age)
                }
            }
            "robot_experience" => {
                self.robot_experience = if unknown {
                    None
                } else {
                    let expected = "1 (none) to 5 (works with robots)";
                    let level: u8 = value.parse().map_err(|_| bad("robot_experience", expected))?;
                    if !(1..=5).contains(&level) {
                        return Err(bad("robot_experience", expected));
                    }
                    Some(level)
                }
            }
            "writing_hand" => {
                self.writing_hand = if unknown {
                    None
                } else {
                    Some(parse_hand(value).ok_or_else(|| bad("writing_hand", "left or right"))?)
                }
            }
            "has_pets" => {
                self.has_pets =
                    if unknown { None } else { Some(parse_yes_no(value).ok_or_else(|| bad("has_pets", "yes or no"))?) }
            }
            other => {
                return Err(ProfileError::UnknownAttribute {
                    name: other.to_string(),
                    suggestion: stdx::suggest::did_you_mean(other, ATTRIBUTES.iter().copied()).map(str::to_string),
                })
            }
        }
        Ok(())
    }

    /// Whether every known value is one [`Profile::set`] accepts: the fields are public, so
    /// a profile built in code may hold an age of 300, which the database refuses to write.
    pub fn check(&self) -> Result<(), ProfileError> {
        let mut again = Profile::default();
        for (attribute, value) in self.values() {
            again.set(attribute, &value)?;
        }
        Ok(())
    }

    /// Each attribute's value as text, `unknown` when not known, in [`ATTRIBUTES`] order.
    pub fn values(&self) -> [(&'static str, String); 5] {
        let text = |v: Option<String>| v.unwrap_or_else(|| "unknown".to_string());
        [
            ("gender", text(self.gender.map(|g| g.to_string()))),
            ("age", text(self.age.map(|a| a.to_string()))),
            ("robot_experience", text(self.robot_experience.map(|e| e.to_string()))),
            ("writing_hand", text(self.writing_hand.map(|h| h.to_string()))),
            ("has_pets", text(self.has_pets.map(|p| if p { "yes" } else { "no" }.to_string()))),
        ]
    }
}

fn parse_gender(value: &str) -> Option<Gender> {
    match value.to_ascii_lowercase().as_str() {
        "female" | "f" | "woman" => Some(Gender::Female),
        "male" | "m" | "man" => Some(Gender::Male),
        "other" => Some(Gender::Other),
        _ => None,
    }
}

fn parse_hand(value: &str) -> Option<Hand> {
    match value.to_ascii_lowercase().as_str() {
        "left" => Some(Hand::Left),
        "right" => Some(Hand::Right),
        _ => None,
    }
}

fn parse_yes_no(value: &str) -> Option<bool> {
    match value.to_ascii_lowercase().as_str() {
        "yes" | "true" => Some(true),
        "no" | "false" => Some(false),
        _ => None,
    }
}

impl fmt::Display for Gender {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Gender::Female => "female",
            Gender::Male => "male",
            Gender::Other => "other",
        })
    }
}

impl fmt::Display for Hand {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Hand::Left => "left",
            Hand::Right => "right",
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_attribute_round_trips_through_its_text_and_unknown_forgets_it() {
        let mut profile = Profile::default();
        for (attribute, value) in [
            ("gender", "female"),
            ("age", "34"),
            ("robot_experience", "2"),
            ("writing_hand", "left"),
            ("has_pets", "yes"),
        ] {
            profile.set(attribute, value).unwrap();
        }
        let shown: Vec<String> = profile.values().iter().map(|(_, v)| v.clone()).collect();
        assert_eq!(shown, ["female", "34", "2", "left", "yes"]);
        let mut again = Profile::default();
        for (attribute, value) in profile.values() {
            again.set(attribute, &value).unwrap();
        }
        assert_eq!(again, profile);
        for attribute in ATTRIBUTES {
            profile.set(attribute, "unknown").unwrap();
        }
        assert!(profile.is_empty());
    }

    #[test]
    fn out_of_range_values_are_refused_never_clamped() {
        let mut profile = Profile::default();
        assert!(profile.set("age", "121").is_err());
        assert!(profile.set("age", "-3").is_err());
        assert!(profile.set("robot_experience", "0").is_err());
        assert!(profile.set("robot_experience", "6").is_err());
        assert!(profile.set("has_pets", "maybe").is_err());
        assert!(profile.is_empty());
        let wrong = profile.set("pets", "yes").unwrap_err();
        assert!(wrong.hint().contains("has_pets"), "{}", wrong.hint());
    }

    #[test]
    fn check_refuses_what_set_would_refuse() {
        let mut profile = Profile { gender: Some(Gender::Other), age: Some(120), ..Profile::default() };
        assert_eq!(profile.check(), Ok(()));
        profile.robot_experience = Some(0);
        assert!(profile.check().unwrap_err().to_string().starts_with("`robot_experience` cannot be `0`"));
        profile.robot_experience = None;
        profile.age = Some(300);
        assert!(profile.check().unwrap_err().to_string().starts_with("`age` cannot be `300`"));
    }
}
