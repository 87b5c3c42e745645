//! Shared fixtures.
#![allow(dead_code)]

use frta_alloc::{Point, RobotView, TaskView};
use frta_token::{RobotId, TaskId};

pub(crate) fn task(id: u32, x: f64, y: f64, target_type: usize) -> TaskView {
    TaskView {
        id: TaskId(id),
        position: Point::new(x, y),
        target_type,
        execution_ticks: 10,
        stimulus: 0.6,
    }
}

pub(crate) fn robot<'a>(affinity: &'a [f64], x: f64, y: f64, available: u32) -> RobotView<'a> {
    RobotView {
        id: RobotId(7),
        position: Point::new(x, y),
        planned: Point::new(x, y),
        available,
        busy: false,
        speed: 1.0,
        affinity,
    }
}

/// A small hand-checkable situation: robot with AS combination a0 ([1, 0, 0.3, 0.5]) at the
/// origin, eight tasks of the four types around it.
pub(crate) fn golden() -> (Vec<f64>, Vec<TaskView>) {
    let affinity = vec![1.0, 0.0, 0.3, 0.5];
    let tasks = vec![
        task(0, 10.0, 0.0, 0),
        task(1, 5.0, 0.0, 1),
        task(2, 0.0, 20.0, 2),
        task(3, 30.0, 40.0, 3),
        task(4, 60.0, 80.0, 0),
        task(5, -40.0, 30.0, 0),
        task(6, 15.0, 15.0, 3),
        task(7, 100.0, 0.0, 2),
    ];
    (affinity, tasks)
}
