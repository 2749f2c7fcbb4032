//! The number types the contact law is written over: `f64`, one contact at a time (every pair
//! loop by default), and `wide`'s `f64x4`, four contacts at a time (the reference engine's lane
//! pass, `engine::lanes`).
//!
//! The law is one generic implementation (`contact.rs`); a number type says only how a branch
//! of it is taken. A scalar takes one side and computes nothing of the other; four lanes compute
//! both sides and keep, lane by lane, the one the mask picks. Every other operation is one IEEE
//! operation per lane on both types (no fused multiply-add, nothing reassociated), so a lane
//! gives the bits the scalar gives on the same contact: the test is `engine::lanes`'s.

use std::ops::{Add, AddAssign, Div, Mul, Neg, Sub};
use wide::f64x4;

/// A number type of the contact law: `f64` or four `f64` lanes.
pub trait Real:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
{
    /// Where a comparison holds: `bool`, or one all-ones or all-zeros lane each.
    type Mask: Copy;

    /// The number with `x` in every lane.
    fn splat(x: f64) -> Self;
    fn sqrt(self) -> Self;
    fn abs(self) -> Self;
    /// The magnitude of `self` with the sign bit of `sign`.
    fn copysign(self, sign: Self) -> Self;
    fn lt(self, other: Self) -> Self::Mask;
    fn gt(self, other: Self) -> Self::Mask;
    fn eq(self, other: Self) -> Self::Mask;
    /// `then()` where `mask` holds and `otherwise()` elsewhere. A scalar calls only the side it
    /// takes, so that the scalar law does no work on the branch it does not take.
    fn pick(
        mask: Self::Mask,
        then: impl FnOnce() -> Self,
        otherwise: impl FnOnce() -> Self,
    ) -> Self;

    /// The larger of the two: `self` where `self > other`, else `other`. Written as that
    /// comparison on both types, so that the two agree on the sign of a zero too (`f64::max`
    /// leaves max(-0, +0) to the platform).
    #[inline(always)]
    fn max(self, other: Self) -> Self {
        Self::pick(self.gt(other), || self, || other)
    }

    /// The smaller of the two, as [`Real::max`].
    #[inline(always)]
    fn min(self, other: Self) -> Self {
        Self::pick(self.lt(other), || self, || other)
    }
}

impl Real for f64 {
    type Mask = bool;

    #[inline(always)]
    fn splat(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64::abs(self)
    }
    #[inline(always)]
    fn copysign(self, sign: Self) -> Self {
        f64::copysign(self, sign)
    }
    #[inline(always)]
    fn lt(self, other: Self) -> bool {
        self < other
    }
    #[inline(always)]
    fn gt(self, other: Self) -> bool {
        self > other
    }
    #[inline(always)]
    fn eq(self, other: Self) -> bool {
        self == other
    }
    #[inline(always)]
    fn pick(mask: bool, then: impl FnOnce() -> Self, otherwise: impl FnOnce() -> Self) -> Self {
        if mask {
            then()
        } else {
            otherwise()
        }
    }
}

impl Real for f64x4 {
    type Mask = f64x4;

    #[inline(always)]
    fn splat(x: f64) -> Self {
        f64x4::splat(x)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64x4::sqrt(self)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64x4::abs(self)
    }
    #[inline(always)]
    fn copysign(self, sign: Self) -> Self {
        f64x4::copysign(self, sign)
    }
    #[inline(always)]
    fn lt(self, other: Self) -> f64x4 {
        self.simd_lt(other)
    }
    #[inline(always)]
    fn gt(self, other: Self) -> f64x4 {
        self.simd_gt(other)
    }
    #[inline(always)]
    fn eq(self, other: Self) -> f64x4 {
        self.simd_eq(other)
    }
    #[inline(always)]
    fn pick(mask: f64x4, then: impl FnOnce() -> Self, otherwise: impl FnOnce() -> Self) -> Self {
        mask.select(then(), otherwise())
    }
}

/// A 2-D vector of a law's number type: the contact normal and the relative velocity, one
/// contact's or four lanes'. Its operations are the ones the crate's `Vec2` (nalgebra) performs
/// on the same components, in the same order, so an `f64` one gives `Vec2`'s bits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct V2<R> {
    pub x: R,
    pub y: R,
}

impl<R: Real> V2<R> {
    #[inline(always)]
    pub fn new(x: R, y: R) -> Self {
        V2 { x, y }
    }
    #[inline(always)]
    pub fn dot(self, o: Self) -> R {
        self.x * o.x + self.y * o.y
    }
    #[inline(always)]
    pub fn norm_squared(self) -> R {
        self.x * self.x + self.y * self.y
    }
    /// A quarter turn counter-clockwise: the contact tangent s of a normal n.
    #[inline(always)]
    pub fn perp(self) -> Self {
        V2::new(-self.y, self.x)
    }
    #[inline(always)]
    pub fn scale(self, k: R) -> Self {
        V2::new(self.x * k, self.y * k)
    }
    #[inline(always)]
    pub fn div(self, k: R) -> Self {
        V2::new(self.x / k, self.y / k)
    }
}

impl<R: Real> Add for V2<R> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        V2::new(self.x + o.x, self.y + o.y)
    }
}

impl<R: Real> Sub for V2<R> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        V2::new(self.x - o.x, self.y - o.y)
    }
}

impl From<super::Vec2> for V2<f64> {
    #[inline(always)]
    fn from(v: super::Vec2) -> Self {
        V2::new(v.x, v.y)
    }
}

impl From<V2<f64>> for super::Vec2 {
    #[inline(always)]
    fn from(v: V2<f64>) -> Self {
        super::Vec2::new(v.x, v.y)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each operation of a lane is the scalar's on that lane, signs of zero included.
    #[test]
    fn every_lane_operation_is_the_scalar_one() {
        let a = [1.5, -0.0, 0.0, -3.25e-7];
        let b = [-2.0, 0.0, -0.0, 7.0];
        let (la, lb) = (f64x4::new(a), f64x4::new(b));
        let same = |lanes: f64x4, scalar: &dyn Fn(f64, f64) -> f64| {
            for (k, got) in lanes.to_array().into_iter().enumerate() {
                assert_eq!(got.to_bits(), scalar(a[k], b[k]).to_bits(), "lane {k}");
            }
        };
        same(Real::max(la, lb), &|x, y| Real::max(x, y));
        same(Real::min(la, lb), &|x, y| Real::min(x, y));
        same(Real::copysign(la, lb), &|x, y| Real::copysign(x, y));
        same(Real::abs(la), &|x, _| Real::abs(x));
        same(Real::sqrt(Real::abs(la)), &|x, _| x.abs().sqrt());
        same(
            <f64x4 as Real>::pick(la.gt(lb), || la / lb, || la * lb),
            &|x, y| if x > y { x / y } else { x * y },
        );
        // max and min by comparison: max(-0, +0) is +0, the second operand, on both.
        assert_eq!(Real::max(-0.0f64, 0.0).to_bits(), 0.0f64.to_bits());
    }
}
