;; The paper's baseline 'partially occluded': two blocks touching side by side; block1, nearer the camera, hides the lower part of block2's front. Goal: block2 on block1.
;; Geometry and sizes: domains/tabletop.geometry.toml. Poses are metres (radians for yaw) in the
;; parent's support frame; the table frame's origin is the centre of the table top, x to the
;; right and y away from the robot, whose head camera looks down from about (0, -0.9, 1.2).
(define (problem two-blocks-touching)
  (:domain tabletop)
  (:objects
    table - table
    pr2 - robot
    table-top block-6cm - shape
    block1 block2 - solid)
  (:init
    (geometry table table-top)
    (geometry block1 block-6cm) (geometry block2 block-6cm)
    (on block1 table) (on block2 table)
    (clear block1) (clear block2)
    (handempty pr2)
    (= (x block1) 0.0) (= (y block1) -0.03) (= (yaw block1) 0.0)
    (= (x block2) 0.025) (= (y block2) 0.03) (= (yaw block2) 0.0))
  (:goal (and (on block2 block1))))
