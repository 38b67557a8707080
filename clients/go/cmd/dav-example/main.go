// dav-example drives Dav through its device server: it lists the devices, reads the laser
// and the odometry, and commands the base. Output is one JSON object a line.
//
//	go run ./cmd/dav-example -server 127.0.0.1:6665 -v 0.2 -omega 0.1
package main

import (
	"encoding/json"
	"flag"
	"fmt"
	"os"
	"time"

	"dav.example/client/dav"
)

func fail(err error) {
	fmt.Fprintln(os.Stderr, "dav-example: error:", err)
	os.Exit(1)
}

func main() {
	server := flag.String("server", "127.0.0.1:6665", "HOST:PORT of the device server")
	secret := flag.String("secret", os.Getenv("DAV_SECRET"), "the server's shared secret")
	v := flag.Float64("v", 0.2, "forward speed to command (m/s)")
	omega := flag.Float64("omega", 0.0, "turning rate to command (rad/s)")
	seconds := flag.Float64("seconds", 0.5, "how long to drive")
	flag.Parse()
	var key []byte
	if *secret != "" {
		key = []byte(*secret)
	}
	c, err := dav.Dial(*server, "go-example", key)
	if err != nil {
		fail(err)
	}
	defer c.Close()
	devices, err := c.Devices()
	if err != nil {
		fail(err)
	}
	out := json.NewEncoder(os.Stdout)
	names := []string{}
	for _, d := range devices {
		names = append(names, d.Name)
	}
	out.Encode(map[string]any{"devices": names})
	for _, step := range []struct {
		name   string
		access uint8
	}{{"laser", dav.AccessRead}, {"base", dav.AccessRead | dav.AccessWrite}} {
		if err := c.Open(step.name, step.access); err != nil {
			fail(err)
		}
	}
	end := time.Now().Add(time.Duration(*seconds * float64(time.Second)))
	for time.Now().Before(end) {
		if err := c.Command("base", []float64{*v, *omega}); err != nil {
			fail(err)
		}
		time.Sleep(50 * time.Millisecond)
	}
	data, err := c.ReadAll()
	if err != nil {
		fail(err)
	}
	laser, base := data["laser"], data["base"]
	nearest := laser.Value.Values[0]
	for _, r := range laser.Value.Values {
		if r < nearest {
			nearest = r
		}
	}
	out.Encode(map[string]any{
		"laser_beams": len(laser.Value.Values), "nearest": nearest, "time": base.Time,
		"odometry": base.Value.Values[:3], "velocity": base.Value.Values[3:6],
	})
	err = c.Command("base", []float64{99, 0, 1})
	out.Encode(map[string]any{"bad_command": fmt.Sprint(err)})
}
