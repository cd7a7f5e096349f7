//! Named continuous states and the solver's flat vector: the packing is generated from the
//! struct's fields, in their order, in one place ([`named_state!`]), never by literal index.
//!
//! A state is a struct of scalars (`T`) and nested states (another named state): its length,
//! its names (nested names with an optional prefix: `energy_` + `gravity_j`), packing and
//! unpacking all follow from the field list, so adding a field moves every offset with it.

/// A state packed into and out of a flat slice of scalars, field by field.
pub trait Layout<T: Copy>: Sized {
    /// Number of scalars.
    const LEN: usize;
    /// Writes the scalars, in order, into `out[..LEN]`.
    fn write(&self, out: &mut [T]);
    /// Reads them back from `y[..LEN]`.
    fn read(y: &[T]) -> Self;
    /// The first scalar (a value to fill a fresh array with before [`Self::write`]); `None`
    /// for a state without scalars.
    fn first(&self) -> Option<T>;
    /// The scalars' names: a scalar field is `prefix` + `field`; a nested state's are its own
    /// fields' names after `prefix`.
    fn names(field: &str, prefix: &str, out: &mut Vec<String>);
}

/// A scalar is a state of length 1.
impl<T: Copy> Layout<T> for T {
    const LEN: usize = 1;
    fn write(&self, out: &mut [T]) {
        // The caller hands each part a slice of exactly its LEN.
        if let [x] = out {
            *x = *self;
        }
    }
    fn read(y: &[T]) -> Self {
        match y {
            [x] => *x,
            _ => unreachable!("a scalar's slice holds one value, got {}", y.len()),
        }
    }
    fn first(&self) -> Option<T> {
        Some(*self)
    }
    fn names(field: &str, prefix: &str, out: &mut Vec<String>) {
        out.push(format!("{prefix}{field}"));
    }
}

/// Declares a state struct generic over its scalar `T` and generates its [`Layout`]: `LEN`,
/// `write`/`read` at running offsets, names, and `pack`/`unpack` to `[T; LEN]` with the names
/// as `state_names()`. A nested field may carry a name prefix: `energy: Energies<T> = "energy_"`
/// (any `&'static str` expression).
///
/// A second form takes one more type parameter, a part of the composition
/// (`pub struct FullState<T, P: DrivelinePart = NoPart>`, fields such as `P::State<T>`): its
/// `pack`/`unpack` are generic over the array length, checked at compile time against `LEN`,
/// and its names are formed once per part type.
#[macro_export]
macro_rules! named_state {
    (
        $(#[$meta:meta])*
        pub struct $name:ident<$t:ident $(= $tdef:ty)?> {
            $( $(#[$fmeta:meta])* pub $field:ident : $fty:ty $(= $prefix:expr)? ),* $(,)?
        }
    ) => {
        $(#[$meta])*
        pub struct $name<$t $(= $tdef)?> {
            $( $(#[$fmeta])* pub $field: $fty, )*
        }

        $crate::named_state!(@layout [$t: Copy] [$name<$t>] $t; $( $field : $fty $(= $prefix)? ),*);

        impl<$t: Copy> $name<$t> {
            /// The solver's state vector (generated from the fields' order: the only place
            /// that knows it).
            pub fn pack(&self) -> [$t; <$name<f64> as $crate::sim::layout::Layout<f64>>::LEN] {
                $crate::sim::layout::pack(self)
            }

            /// Inverse of [`Self::pack`].
            pub fn unpack(y: &[$t; <$name<f64> as $crate::sim::layout::Layout<f64>>::LEN]) -> Self {
                <Self as $crate::sim::layout::Layout<$t>>::read(y)
            }
        }

        impl $name<f64> {
            /// The names of the packed scalars, in [`Self::pack`]'s order.
            pub fn state_names() -> &'static [&'static str] {
                static NAMES: std::sync::LazyLock<Vec<&'static str>> =
                    std::sync::LazyLock::new($crate::sim::layout::leaked_names::<$name<f64>>);
                &NAMES
            }
        }
    };
    (
        $(#[$meta:meta])*
        pub struct $name:ident<$t:ident $(= $tdef:ty)?, $p:ident : $pb:path $(= $pdef:ty)?> {
            $( $(#[$fmeta:meta])* pub $field:ident : $fty:ty $(= $prefix:expr)? ),* $(,)?
        }
    ) => {
        $(#[$meta])*
        pub struct $name<$t $(= $tdef)?, $p: $pb $(= $pdef)?>
        where
            $t: Copy + std::fmt::Debug + PartialEq,
        {
            $( $(#[$fmeta])* pub $field: $fty, )*
        }

        $crate::named_state!(@layout [$t: Copy + std::fmt::Debug + PartialEq, $p: $pb] [$name<$t, $p>] $t; $( $field : $fty $(= $prefix)? ),*);

        impl<$t: Copy + std::fmt::Debug + PartialEq, $p: $pb> $name<$t, $p> {
            /// The solver's state vector of length `N` (generated from the fields' order: the
            /// only place that knows it); `N` must be `LEN` (checked at compile time).
            pub fn pack<const N: usize>(&self) -> [$t; N] {
                const { assert!(<Self as $crate::sim::layout::Layout<$t>>::LEN == N, "the array is not the state's length") };
                $crate::sim::layout::pack(self)
            }

            /// Inverse of [`Self::pack`].
            pub fn unpack<const N: usize>(y: &[$t; N]) -> Self {
                const { assert!(<Self as $crate::sim::layout::Layout<$t>>::LEN == N, "the array is not the state's length") };
                <Self as $crate::sim::layout::Layout<$t>>::read(y)
            }
        }

        impl<$p: $pb + 'static> $name<f64, $p> {
            /// The names of the packed scalars, in [`Self::pack`]'s order (formed once per
            /// part type).
            pub fn state_names() -> &'static [&'static str] {
                $crate::sim::layout::names_of::<$name<f64, $p>>()
            }
        }
    };
    (@layout [$($gen:tt)*] [$ty:ty] $t:ident; $( $field:ident : $fty:ty $(= $prefix:expr)? ),*) => {
        impl<$($gen)*> $crate::sim::layout::Layout<$t> for $ty {
            const LEN: usize = 0 $( + <$fty as $crate::sim::layout::Layout<$t>>::LEN )*;
            #[inline]
            fn write(&self, out: &mut [$t]) {
                let mut at = 0;
                $(
                    let len = <$fty as $crate::sim::layout::Layout<$t>>::LEN;
                    $crate::sim::layout::Layout::<$t>::write(&self.$field, &mut out[at..at + len]);
                    at += len;
                )*
                let _ = at;
            }
            #[inline]
            fn read(y: &[$t]) -> Self {
                let mut at = 0;
                $(
                    let len = <$fty as $crate::sim::layout::Layout<$t>>::LEN;
                    let $field = <$fty as $crate::sim::layout::Layout<$t>>::read(&y[at..at + len]);
                    at += len;
                )*
                let _ = at;
                Self { $( $field, )* }
            }
            fn first(&self) -> Option<$t> {
                None $( .or_else(|| $crate::sim::layout::Layout::<$t>::first(&self.$field)) )*
            }
            fn names(_field: &str, prefix: &str, out: &mut Vec<String>) {
                $(
                    let inner: &str = $crate::named_state!(@prefix $( $prefix )?);
                    <$fty as $crate::sim::layout::Layout<$t>>::names(stringify!($field), &format!("{prefix}{inner}"), out);
                )*
            }
        }
    };
    (@prefix $p:expr) => { $p };
    (@prefix) => { "" };
}

/// `x` packed into an array of its length (the array is filled with its first scalar first).
#[inline]
pub fn pack<T: Copy, S: Layout<T>, const N: usize>(x: &S) -> [T; N] {
    match x.first() {
        Some(f) => {
            let mut y = [f; N];
            x.write(&mut y);
            y
        }
        None => unreachable!("a state packed into {N} scalars has a first one"),
    }
}

/// The position in the packed vector of the scalar that `field` picks out of a state: the
/// one nonzero entry of a state packed with that scalar alone set (no literal index).
pub fn index_of<S: Layout<f64>>(field: impl Fn(&mut S) -> &mut f64) -> usize {
    let mut s = S::read(&vec![0.0; S::LEN]);
    *field(&mut s) = 1.0;
    let mut out = vec![0.0; S::LEN];
    s.write(&mut out);
    out.iter().position(|&x| x == 1.0).expect("the field is one of the state's scalars")
}

/// The names of `S`'s scalars, leaked once (a static table's entries).
pub fn leaked_names<S: Layout<f64>>() -> Vec<&'static str> {
    let mut v = Vec::new();
    S::names("", "", &mut v);
    v.into_iter().map(|s| &*Box::leak(s.into_boxed_str())).collect()
}

/// [`leaked_names`] of a generic state, formed once per type (a static in a generic function
/// is one for all its instances, so the table is keyed by the type).
pub fn names_of<S: Layout<f64> + 'static>() -> &'static [&'static str] {
    cached::<S>(|| {
        let mut v = Vec::new();
        S::names("", "", &mut v);
        v
    })
}

/// A table of names formed by `make` once per type `K` and kept for the program's life.
pub fn cached<K: 'static>(make: impl FnOnce() -> Vec<String>) -> &'static [&'static str] {
    use std::any::TypeId;
    use std::collections::HashMap;
    use std::sync::{LazyLock, Mutex};
    static TABLE: LazyLock<Mutex<HashMap<TypeId, &'static [&'static str]>>> = LazyLock::new(Default::default);
    let mut table = TABLE.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
    table.entry(TypeId::of::<K>()).or_insert_with(|| {
        let names: Vec<&'static str> = make().into_iter().map(|s| &*Box::leak(s.into_boxed_str())).collect();
        Box::leak(names.into_boxed_slice())
    })
}

#[cfg(test)]
mod tests {
    use super::Layout;

    crate::named_state! {
        /// Two scalars.
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct Inner<T> {
            /// a.
            pub a_m: T,
            /// b.
            pub b_m: T,
        }
    }

    crate::named_state! {
        /// A scalar, a nested state with a prefix, another without, a scalar.
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct Outer<T> {
            /// x.
            pub x_m: T,
            /// The first inner part.
            pub left: Inner<T> = "left_",
            /// The second.
            pub right: Inner<T>,
            /// z.
            pub z_m: T,
        }
    }

    #[test]
    fn the_layout_follows_the_fields() {
        let o = Outer { x_m: 1.0, left: Inner { a_m: 2.0, b_m: 3.0 }, right: Inner { a_m: 4.0, b_m: 5.0 }, z_m: 6.0 };
        assert_eq!(<Outer<f64> as Layout<f64>>::LEN, 6);
        assert_eq!(o.pack(), [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
        assert_eq!(Outer::unpack(&o.pack()), o);
        assert_eq!(Outer::state_names(), &["x_m", "left_a_m", "left_b_m", "a_m", "b_m", "z_m"]);
        let i = Inner { a_m: 7.0, b_m: 8.0 };
        assert_eq!((Inner::unpack(&i.pack()), Inner::state_names()), (i, &["a_m", "b_m"][..]));
    }
}
