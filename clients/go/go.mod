module dav.example/client

go 1.19
